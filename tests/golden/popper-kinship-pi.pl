grandparent(A,B) :- father(C,B), \+ mother(_,A).
% grandparent/2: training accuracy 1.0000
