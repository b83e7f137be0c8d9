f(A) :- has_car(A,B), has_load(B,C), hexagon(C), three_load(C), roof_open(B).
f(A) :- has_car(A,B), has_load(B,C), has_car(A,D), has_load(D,E), hexagon(E), triangle(C).
f(A) :- has_car(A,B), roof_flat(B), long(B), has_car(A,C), roof_open(C), short(C).
f(A) :- has_car(A,B), has_load(B,C), rectangle(C), has_load(B,D), diamond(D).
% f/1: training accuracy 1.0000
