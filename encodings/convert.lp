% The convert frame, added to plan.lp when the goal is reached from the start
% neither by uncrossing alone nor by crossing alone: a plan goes down by UO
% steps (transitions of the search from the start) and then up by CO steps
% (the inverses of the transitions of the search from the goal), joined at a
% state both searches reach. The driver gives
%   down(E): transition E is a UO step of the search from the start only;
%   up(E):   transition E is a CO step of the search from the goal only
% (a transition both searches give, an AO_III move say, is in neither and may
% come in either part).

#defined down/1.
#defined up/1.

#program step(t).

% Once the plan has gone up, it never goes down again.
:- occ(E,t), down(E), occ(E2,T), up(E2), T < t.
