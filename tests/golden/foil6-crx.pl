'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- I = 'Ft', O > 235.0.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- I = 'Ft', N =< 106.0, B =< 27.0.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- I = 'Ft', C > 1.5, C =< 6.8, B > 41.0.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- I = 'Ft', H > 0.6, D = 'Cu', N =< 208.0, O =< 2.0, F \= 'Eq'.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- I = 'Ft', N > 206.0, C =< 4.46, M = 'Gg', K =< 2.0.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- K > 2.0, C > 4.0, B =< 37.0.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- I = 'Ft', F = 'Ex'.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- D = 'Cl'.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- N > 388.0, G = 'Eh'.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- C =< 1.14, N > 294.0, C > 0.8.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- I = 'Ft', F = 'Ew'.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- C =< 0.4, N > 226.0, B > 33.6.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- B =< 24.0, G = 'Ebb'.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- F = 'Eq', B > 31.0, A \= 'Ab'.
% is_+/15: training accuracy 0.9656
