sort(A,B) :- append(A,A,B).
sort(A,B) :- components(B,C,D), components(A,E,F), partition(E,F,G,H), sort(G,I), components(J,E,H), append(I,J,B), sort(D,D).
sort(A,B) :- components(B,C,D), components(A,E,F), sort(F,G), partition(C,D,H,D), components(B,E,G).
sort(A,B) :- components(B,C,D), components(A,E,F), sort(F,G), partition(E,F,H,I), components(D,E,J), partition(C,D,K,D), \+ partition(E,G,_,I), components(G,C,J).
% sort/2: training accuracy 1.0000
