f(A,B) :- gender(B,C), gender(A,C), movie(D,A), movie(D,B).
f(A,B) :- director(B), movie(C,B), movie(C,A), actor(A).
% f/2: training accuracy 1.0000
