% A fixed end (the fixture of the case study) cannot be moved: no type-IV
% operation pulls that end out of, or lays it over, a crossing.

#program step(t).

:- fixed(E), occ(uo_iv(_,E),t).
