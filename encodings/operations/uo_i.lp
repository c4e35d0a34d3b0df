% UO_I(i): Reidemeister move I undone. The two symbols of crossing i are
% adjacent, so the segment between them is a kink; pulling it straight
% removes crossing i.

operation(uo_i, co_i, 0).  % name, inverse, place in the successor order

kink(uo_i(C),p(C,X),p(C,Y),S) :- segment(p(C,X),p(C,Y),S).
applicable(O,S) :- kink(O,_,_,S).
removes(uo_i(C),C,S) :- applicable(uo_i(C),S).

% b, swing: grasp the loop at its midpoint and turn it over about the line
%   through the crossing perpendicular to the loop there; the two legs change
%   sides and the crossing opens into a bend (the writhe goes into twist).
% c, along: pull a tail (the segment entering or leaving the kink) along its
%   axis away from the crossing; the loop runs out through the crossing.
% a: none. Both parts of a kink belong to the loop, so neither can move as a
%   rigid body without carrying the other along (that is the b motion).
move(O,b,seg(P,Q),swing,S) :- kink(O,P,Q,S).
move(O,c,seg(A,P),along,S) :- kink(O,P,_,S), segment(A,P,S).
move(O,c,seg(Q,B),along,S) :- kink(O,_,Q,S), segment(Q,B,S).
