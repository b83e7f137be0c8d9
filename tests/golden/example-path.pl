path(A,B) :- edge(A,B).
path(A,B) :- edge(C,B), path(A,C).
% path/2: training accuracy 1.0000
