sort(A,B) :- append(A,A,B).
sort(A,B) :- components(B,C,D), components(A,E,F), sort(F,G), partition(C,D,H,D), components(B,E,G).
sort(A,B) :- components(B,C,D), components(A,E,F), sort(F,G), partition(E,F,H,I), components(D,J,K), components(G,C,K), components(D,E,I).
sort(A,B) :- components(B,C,D), components(A,E,F), sort(F,G), partition(E,F,H,I), components(D,J,K), components(K,E,I), append(G,K,B).
sort(A,B) :- components(B,C,D), components(A,E,F), partition(E,F,G,H), partition(C,D,I,D), components(D,J,K), \+ partition(J,G,G,I), \+ append(K,F,A), components(K,E,H).
% sort/2: training accuracy 0.9974
