% One hand approaching from the front (paper, section V): only type-IV
% operations, which one manipulator can do without turning the rope over.

#program step(t).

one_handed(uo_iv(C,E),t) :- applicable(uo_iv(C,E),t).
:- occ(O,t), not one_handed(O,t).
