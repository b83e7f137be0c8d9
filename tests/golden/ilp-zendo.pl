zendo(A) :- piece(A,B), size(B,C), contact(B,D), C =< 0.4, red(D).
% zendo/1: training accuracy 1.0000
