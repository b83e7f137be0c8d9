sort(A,B) :- A = B, A = '[]'.
sort(A,B) :- components(B,C,D), components(A,E,F), sort(F,G), components(B,E,G), D = '[]'.
sort(A,B) :- components(B,C,D), components(A,E,F), sort(F,G), components(D,H,I), components(B,E,G), lt(C,H).
sort(A,B) :- components(B,C,D), components(A,E,F), sort(F,G), components(D,H,I), components(G,C,I), sort(B,B).
% sort/2: training accuracy 0.9886
