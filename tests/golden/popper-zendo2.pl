zendo(A) :- piece(A,B), green(B), lhs(B).
zendo(A) :- piece(A,B), coord1(B,C), coord2(B,D), green(B), strange(B), \+ medium(D), coord2(B,C).
zendo(A) :- piece(A,B), coord1(B,C), coord2(B,D), green(B), strange(B), small(D), \+ large(C).
zendo(A) :- piece(A,B), coord1(B,C), coord2(B,D), size(B,E), lhs(B), red(B), small(C), small(D), C \= E.
zendo(A) :- piece(A,B), coord1(B,C), coord2(B,D), size(B,E), green(B), \+ medium(E), \+ small(C), strange(B), medium(D), C \= D.
zendo(A) :- piece(A,B), coord1(B,C), size(B,D), small(D), \+ rhs(B), green(B), medium(C).
% zendo/1: training accuracy 0.8500
