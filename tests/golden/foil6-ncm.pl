choose(A,B,C) :- dec(C,D), mult(A,B,E), mult(C,D,E).
choose(A,B,C) :- mult(B,C,D), dec(B,E), dec(A,F), choose(F,E,G), mult(A,G,D).
% choose/3: training accuracy 1.0000
