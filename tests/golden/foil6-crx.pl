'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- I = 'Ft', N =< O, H > 1.5.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- I = 'Ft', K > 3.5, N =< 130.0.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- I = 'Ft', O > 148.0, F \= 'Ec'.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- I = 'Ft', G = 'Eh', D = 'Cu'.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- I = 'Ft', N =< 106.0, B =< 27.0.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- K > 2.0, G = 'Ev', B > 29.2.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- I = 'Ft', N > 201.0, C =< 3.8, F \= 'Em', J \= L.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- I = 'Ft', H > 0.8, C =< 6.0, C > H, F \= 'Eaa'.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- C =< H, N > 214.0, N =< 236.0.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- C =< H, N > 296.0, I = J, H =< 3.0.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- C =< H, C > 4.0, A = 'Ab'.
'is_+'(A,B,C,D,E,F,G,H,I,J,K,L,M,N,O) :- D = 'Cl'.
% is_+/15: training accuracy 0.9742
