% A fixed end (the fixture of the case study) is clamped: no operation moves
% it (clamped_ends.lp).

clamped(E) :- fixed(E).

% The fixture clamps the terminal segment of the fixed end: no grasp holds it
% (so the candidate grasps are made, grasps.lp).
excludes_grasps.
excluded(O,G,S) :- fixed(left), candidate(O,G,S), G = g(_,seg(el,_),_,_).
excluded(O,G,S) :- fixed(left), candidate(O,G,S), G = g(_,part(_,seg(el,_)),_,_).
excluded(O,G,S) :- fixed(right), candidate(O,G,S), G = g(_,seg(_,er),_,_).
excluded(O,G,S) :- fixed(right), candidate(O,G,S), G = g(_,part(_,seg(_,er)),_,_).

% Knotting (the CO inverse of the step): no dividing point on the fixed
% terminal segment of the successor is grasped. D_C^u lies there when every
% symbol between it and the fixed end is removed by the step.
from_end(left,Q,O,S) :- segment(el,Q,S), gone(Q,O,S).
from_end(left,R,O,S) :- from_end(left,Q,O,S), segment(Q,R,S), gone(R,O,S).
from_end(right,P,O,S) :- segment(P,er,S), gone(P,O,S).
from_end(right,P,O,S) :- from_end(right,Q,O,S), segment(P,Q,S), gone(P,O,S).
co_excluded(O,G,S) :- fixed(E), co_candidate(O,G,S), G = g(_,point(C,X),_,_), from_end(E,p(C,X),O,S).
