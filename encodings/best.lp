% Choosing one plan (--best). Fewest steps come first by construction: the
% driver stops at the first horizon that has a plan. Among those plans, and
% with one of its feasible grasps chosen for every step:
%   option(E,K): grasp K can realize transition E; grasp_type(K,Ty),
%   grasp_side(K,S) with S = front | back | either (given by the driver).

#program step(t).

% One grasp per step, and the side the hand actually approaches from
% (a grasp possible from either side may take either).
1 { use(K,t) : option(E,K) } 1 :- occ(E,t).
approach(S,t) :- use(K,t), grasp_side(K,S), S != either.
1 { approach(front,t); approach(back,t) } 1 :- use(K,t), grasp_side(K,either).

% Then fewest changes of approach side between consecutive steps,
% then fewest Type-A grasps (moving a whole part rigidly).
side_change(t) :- approach(S,t), approach(S2,t-1), S != S2.
#minimize { 1@2,t : side_change(t) }.
#minimize { 1@1,t : use(K,t), grasp_type(K,a) }.

% The driver reports the cost from these.
#show use/2.
#show side_change/1.
#show type_a(t) : use(K,t), grasp_type(K,a).
