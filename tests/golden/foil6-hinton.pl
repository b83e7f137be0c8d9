'Father'(A,B) :- 'Mother'(C,B), 'Husband'(A,C).
% Father/2: training accuracy 1.0000
'Mother'(A,B) :- 'Father'(C,B), 'Husband'(C,A).
% Mother/2: training accuracy 1.0000
'Husband'(A,B) :- 'Wife'(B,A).
% Husband/2: training accuracy 1.0000
'Wife'(A,B) :- 'Husband'(B,A).
% Wife/2: training accuracy 1.0000
'Son'(A,B) :- 'Daughter'(C,B), 'Brother'(A,C).
% Son/2: training accuracy 1.0000
'Daughter'(A,B) :- 'Son'(C,B), 'Brother'(C,A).
% Daughter/2: training accuracy 1.0000
'Brother'(A,B) :- 'Sister'(B,A).
% Brother/2: training accuracy 1.0000
'Sister'(A,B) :- 'Brother'(B,A).
% Sister/2: training accuracy 1.0000
'Uncle'(A,B) :- 'Husband'(A,C), 'Aunt'(C,B).
% Uncle/2: training accuracy 1.0000
'Aunt'(A,B) :- 'Husband'(C,A), 'Uncle'(C,B).
% Aunt/2: training accuracy 1.0000
'Nephew'(A,B) :- 'Niece'(C,B), 'Brother'(A,C).
% Nephew/2: training accuracy 1.0000
'Niece'(A,B) :- 'Nephew'(C,B), 'Brother'(C,A).
% Niece/2: training accuracy 1.0000
