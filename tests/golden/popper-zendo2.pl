zendo(A) :- piece(A,B), green(B), piece(A,C), red(C), piece(A,D), blue(D).
zendo(A) :- piece(A,B), lhs(B), piece(A,C), green(C), coord1(B,D), coord1(C,D).
% zendo/1: training accuracy 1.0000
