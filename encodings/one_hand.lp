% One hand approaching from the front (paper, section V): only type-IV
% operations, which one manipulator can do without turning the rope over.

#program step(t).

one_handed(uo_iv(C,E),t) :- applicable(uo_iv(C,E),t).
:- occ(O,t), not one_handed(O,t).

% Fig. 6(b): the hand always grasps the upper part at the crossing, from the
% front, so the rope lying on the table never has to be turned over.
% (b-1) up-end crossing (the terminal segment is on top): the terminal
%       segment itself, drawn along its axis out of the crossing.
% (b-2) down-end crossing (the terminal segment is underneath): the upper
%       strand next to the crossing, carried across until the end is free.
% grasps.lp yields a front b-grasp on the terminal segment exactly when it is
% the upper part, and a front a-grasp on the upper part exactly when the
% terminal segment is the lower one; every other candidate is excluded.
fig6(O,g(b,X,front,along),t) :- candidate(O,g(b,X,front,along),t), one_handed(O,t).
fig6(O,g(a,part(upper,X),front,across),t) :- candidate(O,g(a,part(upper,X),front,across),t), one_handed(O,t).
excluded(O,G,t) :- candidate(O,G,t), not fig6(O,G,t).
