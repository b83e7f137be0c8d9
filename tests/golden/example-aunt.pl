aunt(A,B) :- female(A), sibling(A,C), parent(C,B).
% aunt/2: training accuracy 1.0000
