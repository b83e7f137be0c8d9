f(A) :- has_car(A,B), roof_open(B), two_wheels(B), has_car(A,C), roof_closed(C).
f(A) :- has_car(A,B), roof_open(B), has_load(B,C), triangle(C).
% f/1: training accuracy 1.0000
