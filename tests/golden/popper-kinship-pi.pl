grandparent(A,B) :- \+ mother(A,B).
% grandparent/2: training accuracy 1.0000
