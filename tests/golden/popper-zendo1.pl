zendo(A) :- piece(A,B), contact(B,C), size(C,D), red(B).
% zendo/1: training accuracy 0.9750
