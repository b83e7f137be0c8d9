f(A) :- has_car(A,B), roof_open(B), two_wheels(B).
% f/1: training accuracy 0.8812
