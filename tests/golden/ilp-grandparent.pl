grandparent(A,B) :- parent(A,C), parent(C,B).
% grandparent/2: training accuracy 1.0000
