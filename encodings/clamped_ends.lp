% A clamped end (a tie's clamp, or the fixture of the case study, fixed_ends.lp)
% cannot be moved: no operation that moves that end (moves_end/3 of its file)
% pulls it out of, or lays it over, a crossing. The rope beside it may still be
% grasped.

#defined moves_end/3.

blocked(O,S) :- clamped(E), moves_end(O,E,S).
