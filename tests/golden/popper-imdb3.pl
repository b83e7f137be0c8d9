f(A,B) :- gender(B,C), gender(A,C), movie(D,A), movie(D,B).
f(A,B) :- genre(B,C), actor(A), movie(D,A), movie(D,B).
% f/2: training accuracy 0.9999
