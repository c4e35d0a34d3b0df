% One transition: exactly one applicable operation turns the state at t-1
% into the state at t. The driver grounds step(1) for a state and reads one
% successor from each answer set.

#program step(t).

1 { occ(O,t) : applicable(O,t) } 1.

#show occ/2.
