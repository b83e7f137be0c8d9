play(A) :- humidity(A,B), B =< 75.5, \+ rain(A).
play(A) :- humidity(A,B), \+ windy(A), \+ sunny(A).
play(A) :- overcast(A).
% play/1: training accuracy 1.0000
