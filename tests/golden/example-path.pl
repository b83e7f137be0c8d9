path(A,B) :- edge(A,B).
path(A,B) :- edge(A,C), path(C,B).
% path/2: training accuracy 1.0000
