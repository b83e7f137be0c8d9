'Ackermann'(A,B,C) :- succ(B,C), A = 0.
'Ackermann'(A,B,C) :- succ(B,D), succ(E,A), 'Ackermann'(E,D,C), A = 1.
'Ackermann'(A,B,C) :- succ(B,D), succ(E,A), 'Ackermann'(E,D,C), B = 0.
'Ackermann'(A,B,C) :- succ(C,D), succ(E,C), succ(B,F), succ(G,B), succ(H,A), 'Ackermann'(H,B,I), 'Ackermann'(H,E,D), 'Ackermann'(G,H,F), 'Ackermann'(G,I,E).
% Ackermann/3: training accuracy 0.9991
