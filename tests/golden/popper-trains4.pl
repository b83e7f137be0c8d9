f(A) :- has_car(A,B), has_load(B,C), hexagon(C), three_load(C), roof_open(B).
% f/1: training accuracy 0.7510
