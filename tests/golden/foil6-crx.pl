'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- I = 'Ft', O > 235.0, H > 1.0.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- I = 'Ft', N =< 106.0, B =< 27.0.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- I = 'Ft', N > 180.0, O > 5.5.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- I = 'Ft', C > 1.8, O > 140.0.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- I = 'Ft', H > 0.6, D = 'Cu', N =< 208.0, O =< 2.0.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- I = 'Ft', N > 206.0, C =< 4.46, M = 'Gg', K =< 2.0.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- K > 2.0, C > 4.0.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- H > 1.4, F = 'Ex'.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- N > 296.0, C =< 1.2, C > 0.8.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- D = 'Cl'.
% is_+/15: training accuracy 0.9505
