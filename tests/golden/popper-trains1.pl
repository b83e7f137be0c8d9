f(A) :- has_car(A,B), long(B), roof_closed(B), has_car(A,C), three_wheels(C).
% f/1: training accuracy 1.0000
