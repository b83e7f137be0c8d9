ancestor(A,B) :- parent(A,C), ancestor(C,B).
ancestor(A,B) :- parent(A,B).
% ancestor/2: training accuracy 1.0000
