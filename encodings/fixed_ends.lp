% A fixed end (the fixture of the case study) cannot be moved: no type-IV
% operation pulls that end out of, or lays it over, a crossing.

#program step(t).

:- fixed(E), occ(uo_iv(_,E),t).

% The fixture clamps the terminal segment of the fixed end: no grasp holds it.
excluded(O,G,t) :- fixed(left), holds(O,G,el,_,t).
excluded(O,G,t) :- fixed(right), holds(O,G,_,er,t).

% Knotting (the CO inverse of the step): no dividing point on the fixed
% terminal segment of the state at t is grasped. D_C^u lies there when every
% symbol between it and the fixed end at t-1 is removed by the step (after/3
% of state.lp skips the removed symbols).
co_excluded(O,G,t) :- fixed(left), co_candidate(O,G,t), G = g(_,point(C,X),_,_), after(el,p(C,X),t).
co_excluded(O,G,t) :- fixed(right), co_candidate(O,G,t), G = g(_,point(C,X),_,_), after(p(C,X),er,t).
