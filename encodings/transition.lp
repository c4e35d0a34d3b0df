% The transitions of every state of the batch: each applicable operation
% instance that no constraint blocks (an operation needs a grasp, grasps.lp;
% the case study's constraints, fixed_ends.lp and one_hand.lp; the user's own
% files may block more) gives one successor, read by the driver as the links
% that differ from the state it acts on.

#defined blocked/2.

successor(O,S) :- applicable(O,S), not blocked(O,S).

#show successor/2.
#show relink(O,S,A,B) : relink(P,Q,O,S), successor(O,S), code(A,P), code(B,Q).
