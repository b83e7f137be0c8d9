ancestor(A,B) :- parent(C,B), ancestor(A,C).
ancestor(A,B) :- parent(A,B).
% ancestor/2: training accuracy 1.0000
