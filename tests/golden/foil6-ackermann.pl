'Ackermann'(A,B,C) :- succ(B,C), A = 0.
'Ackermann'(A,B,C) :- succ(B,D), succ(E,A), 'Ackermann'(E,D,C), A = 1.
'Ackermann'(A,B,C) :- succ(D,C), succ(B,E), succ(A,F), succ(G,A), succ(H,G), succ(F,I), succ(J,D), 'Ackermann'(H,I,K), 'Ackermann'(E,C,K), B = 0.
'Ackermann'(A,B,C) :- succ(D,B), succ(E,A), 'Ackermann'(A,D,F), 'Ackermann'(E,F,C).
% Ackermann/3: training accuracy 1.0000
