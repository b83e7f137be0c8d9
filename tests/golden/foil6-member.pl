member(A,B) :- components(B,A,C).
member(A,B) :- components(B,C,D), member(A,D).
% member/2: training accuracy 1.0000
