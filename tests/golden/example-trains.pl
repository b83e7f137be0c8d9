eastbound(A) :- has_car(A,B), roof_closed(B), short(B).
% eastbound/1: training accuracy 1.0000
