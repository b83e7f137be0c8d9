zendo(A) :- piece(A,B), green(B), lhs(B).
zendo(A) :- piece(A,B), size(B,C), green(B), strange(B), coord1(B,C).
zendo(A) :- piece(A,B), green(B), piece(A,C), red(C), piece(A,D), blue(D).
% zendo/1: training accuracy 0.9550
