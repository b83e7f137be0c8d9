next_score(A,B,C) :- does(A,B,D), different(B,E), does(A,E,F), beats(D,G), my_true_score(A,B,C), F \= G.
next_score(A,B,C) :- my_succ(D,C), does(A,B,E), different(B,F), does(A,F,G), beats(E,G), my_true_score(A,B,D).
% next_score/3: training accuracy 1.0000
