next_score(A,B,C) :- does(A,B,D), different(B,E), my_true_score(A,B,C).
% next_score/3: training accuracy 0.8491
