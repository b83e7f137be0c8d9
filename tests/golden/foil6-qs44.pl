sort(A,B) :- A = B, append(A,A,C).
sort(A,B) :- components(B,C,D), components(A,E,F), sort(F,G), partition(C,D,H,D), components(B,E,G).
sort(A,B) :- components(B,C,D), components(A,E,F), partition(E,F,G,H), sort(H,I), components(D,E,I), append(G,D,B).
% sort/2: training accuracy 0.9948
