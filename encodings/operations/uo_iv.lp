% UO_IV(i,End): the endpoint move undone. Crossing i is the first one met
% from the left end or the last one before the right end; pulling that end
% out through the crossing removes it. The end used is part of the step.

operation(uo_iv, co_iv, 2).  % name, inverse, place in the successor order (left; right is next)

% terminal(O, P, Q, D, S): the terminal segment P-Q runs from the end to
% crossing i, and D is the other passage of i.
terminal(uo_iv(C,left),el,p(C,X),p(C,Y),S) :- segment(el,p(C,X),S), other(X,Y).
terminal(uo_iv(C,right),p(C,X),er,p(C,Y),S) :- segment(p(C,X),er,S), other(X,Y).
applicable(O,S) :- terminal(O,_,_,_,S).
removes(uo_iv(C,E),C,S) :- applicable(uo_iv(C,E),S).
moves_end(uo_iv(C,E),E,S) :- applicable(uo_iv(C,E),S).

% b, along: draw the terminal segment along its axis through the crossing
%   until the end slips out; the other strand passes the grasp point.
% c, along: pull the one segment adjoining the terminal segment (its
%   continuation beyond C) away from the crossing; the end follows through
%   the crossing and nothing passes the grasp point.
% a, across: carry the other strand at C (the other part of the crossing,
%   held on either of its segments next to C) as a rigid body across the
%   terminal segment towards the end until the end is free; the end passes
%   through the crossing, not through the grasp point. (The part that holds
%   the terminal segment, moved rigidly, is the b motion.)
move(O,b,seg(P,Q),along,S) :- terminal(O,P,Q,_,S).
sweeps(O,b,seg(P,Q),along,S) :- terminal(O,P,Q,_,S).
move(O,c,seg(Q,R),along,S) :- terminal(O,el,Q,_,S), segment(Q,R,S).
move(O,c,seg(R,P),along,S) :- terminal(O,P,er,_,S), segment(R,P,S).
move(O,a,part(L,seg(A,D)),across,S) :- terminal(O,_,_,D,S), D = p(_,Y), level(Y,L), segment(A,D,S).
move(O,a,part(L,seg(D,B)),across,S) :- terminal(O,_,_,D,S), D = p(_,Y), level(Y,L), segment(D,B,S).
