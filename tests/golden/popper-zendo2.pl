zendo(A) :- piece(A,B), green(B), lhs(B).
zendo(A) :- piece(A,B), size(B,C), green(B), strange(B), large(C), coord1(B,C).
zendo(A) :- piece(A,B), green(B), contact(B,C), red(C).
zendo(A) :- piece(A,B), coord1(B,C), coord2(B,D), green(B), small(D), strange(B), \+ contact(B,_), \+ large(C).
zendo(A) :- piece(A,B), coord1(B,C), lhs(B), \+ large(C), red(B), coord2(B,C).
zendo(A) :- piece(A,B), coord1(B,C), coord2(B,D), size(B,E), green(B), large(C), rhs(B), C \= E, \+ medium(D), \+ small(E).
zendo(A) :- piece(A,B), coord1(B,C), coord2(B,D), size(B,E), green(B), \+ medium(E), \+ large(D), \+ rhs(B), C \= D, medium(C).
zendo(A) :- piece(A,B), coord1(B,C), coord2(B,D), size(B,E), green(B), large(C), medium(D), small(E).
% zendo/1: training accuracy 0.8700
