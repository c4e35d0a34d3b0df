% One hand approaching from the front (paper, section V): only operations
% that move an end (type IV), which one manipulator can do without turning
% the rope over.

#defined moves_end/3.

blocked(O,S) :- applicable(O,S), not moves_end(O,_,S).

% Fig. 6(b): the hand always grasps the upper part at the crossing, from the
% front, so the rope lying on the table never has to be turned over.
% (b-1) up-end crossing (the terminal segment is on top): the terminal
%       segment itself, drawn along its axis out of the crossing.
% (b-2) down-end crossing (the terminal segment is underneath): the upper
%       strand next to the crossing, carried across until the end is free.
% grasps.lp yields a front b-grasp on the terminal segment exactly when it is
% the upper part, and a front a-grasp on the upper part exactly when the
% terminal segment is the lower one; every other candidate is excluded (so
% the candidates are made, grasps.lp).
excludes_grasps.
fig6(O,g(b,X,front,along),S) :- candidate(O,g(b,X,front,along),S).
fig6(O,g(a,part(upper,X),front,across),S) :- candidate(O,g(a,part(upper,X),front,across),S).
excluded(O,G,S) :- candidate(O,G,S), not fig6(O,G,S).
