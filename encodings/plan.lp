% The planning frame over the transitions found by the operation encodings:
% one transition per step, no state visited twice, and the goal reached at
% the horizon for the first time. The driver gives
%   start(S), goal(S), edge(E,S,S2): transition E leads from state S to S2.

#program base.

at(S,0) :- start(S).

#program step(t).

% Exactly one transition leaves the current state.
1 { occ(E,t) : edge(E,S,_), at(S,t-1) } 1.
at(S2,t) :- occ(E,t), edge(E,_,S2).

% No state visited twice.
:- at(S,t), at(S,T), T < t.

#program check(t).

% The goal is reached at the horizon, and not before.
#external query(t).
:- query(t), at(S,t), not goal(S).
:- query(t), at(S,T), goal(S), T < t.

#show occ/2.
