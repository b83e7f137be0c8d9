f(A) :- has_car(A,B), three_wheels(B), roof_closed(B).
% f/1: training accuracy 0.9260
