even(A) :- less(A,B), \+ succ(_,A).
even(A) :- succ(B,A), succ(C,B), even(C).
% even/1: training accuracy 1.0000
less(A,B) :- succ(C,B), less(A,C).
less(A,B) :- succ(A,B).
% less/2: training accuracy 1.0000
