path(A,B) :- edge(C,B), path(A,C).
path(A,B) :- edge(A,B).
% path/2: training accuracy 1.0000
