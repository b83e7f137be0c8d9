sort(A,B) :- A = B, A = '[]'.
sort(A,B) :- components(B,C,D), components(A,E,F), sort(F,G), components(B,E,G), D = '[]'.
sort(A,B) :- components(B,C,D), components(A,E,F), sort(F,G), components(D,H,I), lt(C,H), components(B,E,G).
sort(A,B) :- components(B,C,D), components(A,E,F), sort(F,G), components(F,H,I), components(J,E,I), components(G,C,K), sort(J,D), sort(B,B).
sort(A,B) :- components(B,C,D), components(A,E,F), components(F,G,H), components(D,I,J), components(J,K,L), components(H,C,L), sort(B,B), components(A,I,F), components(F,K,H).
sort(A,B) :- components(B,C,D), components(A,E,F), components(F,G,H), components(D,I,J), components(J,K,L), components(H,M,N), L \= '[]', N \= '[]', sort(B,B).
sort(A,B) :- components(B,C,D), components(A,E,F), components(F,G,H), components(D,I,J), components(J,E,K), components(L,G,J), sort(B,B), components(H,C,K), components(F,I,H).
% sort/2: training accuracy 1.0000
