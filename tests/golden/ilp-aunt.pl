aunt(A,B) :- sibling(A,C), parent(C,B).
% aunt/2: training accuracy 1.0000
