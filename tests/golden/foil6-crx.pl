'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- I = 'Ft', O > 235.0.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- I = 'Ft', N =< 106.0, B =< 27.0.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- I = 'Ft', I = J, B > 25.46.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- I = 'Ft', I \= J, D = 'Cu', H > 0.7, N =< 235.0.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- I = 'Ft', N > 220.0, G = 'Eh'.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- I = 'Ft', N > 220.0, H =< 0.86, C > 1.4.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- H > 1.4, C =< 1.14, M = 'Gg'.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- B =< 24.0, B > 23.2, I = 'Ft'.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- F = 'Ex', D = 'Cu'.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- D = 'Cl'.
% is_+/15: training accuracy 0.9527
