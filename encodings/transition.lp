% The transitions of every state of the batch: each applicable operation
% instance that no constraint blocks (an operation needs a grasp, grasps.lp;
% the case study's constraints, fixed_ends.lp and one_hand.lp; the user's own
% files may block more) gives one successor, read by the driver as the links
% that differ from the state it acts on.

#defined blocked/2.

successor(O,S) :- applicable(O,S), not blocked(O,S).

% Shown with the numbers first and the instance last, so that the driver
% reads each atom's text with one split.
#show.
#show successor(S,O) : successor(O,S).
#show relink(S,A,B,O) : relink(P,Q,O,S), successor(O,S), code(A,P), code(B,Q).
