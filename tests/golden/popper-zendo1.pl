zendo(A) :- piece(A,B), contact(B,C), size(C,D), red(B), \+ medium(D).
% zendo/1: training accuracy 1.0000
