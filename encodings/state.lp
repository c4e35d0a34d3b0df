% The crossing state at step T (crossing-states.md §1).
%
% The rope is a path from the left end el through its passages to the right
% end er: next(P,Q,T) says that Q follows P at step T. A passage is p(C,u),
% the upper part of crossing C, or p(C,l), its lower part. Signs belong to
% crossings and never change: sign(C,S) with S = 1 (right-hand helix) or -1.
% Step t applies one operation to the state at t-1 and yields the state at t.

#program base.

% The start state, given by the driver as init_next/2 and sign/2.
next(P,Q,0) :- init_next(P,Q).
crossing(C) :- sign(C,_).
vertex(p(C,u),C) :- crossing(C).
vertex(p(C,l),C) :- crossing(C).
vertex(el,el).
vertex(er,er).
upper(p(C,u)) :- crossing(C).
lower(p(C,l)) :- crossing(C).

#program step(t).

% A segment is named by the passage (or el) it starts from. Its kind:
% uu when both symbols are upper parts, ll when both are lower, else mixed.
segment(P,Q,t-1) :- next(P,Q,t-1).
kind(P,uu,t-1) :- segment(P,Q,t-1), upper(P), upper(Q).
kind(P,ll,t-1) :- segment(P,Q,t-1), lower(P), lower(Q).
kind(P,mixed,t-1) :- segment(P,Q,t-1), not kind(P,uu,t-1), not kind(P,ll,t-1).
present(C,t-1) :- next(p(C,u),_,t-1).

% Effects of the operation chosen at step t: crossings it removes and
% segments whose two symbols it swaps (each operation file says which).
gone(p(C,u),t) :- occ(O,t), removes(O,C,t).
gone(p(C,l),t) :- occ(O,t), removes(O,C,t).
swap(P,Q,t) :- occ(O,t), swaps(O,P,Q,t).

% Removal: each kept symbol links to the next kept one, skipping gone ones.
after(P,Q,t) :- next(P,Q,t-1).
after(P,R,t) :- after(P,Q,t), gone(Q,t), next(Q,R,t-1).
link(P,Q,t) :- after(P,Q,t), not gone(P,t), not gone(Q,t).

% Swapping the symbols of segment P-Q: the block P Q becomes Q P, so
% whatever linked to P now links to Q (the block's new head).
first(P,t) :- swap(P,_,t).
second(Q,t) :- swap(_,Q,t).
head(Q,Q,t) :- link(_,Q,t), not first(Q,t).
head(P,Q,t) :- swap(P,Q,t).
next(Q,P,t) :- swap(P,Q,t).
next(P,H,t) :- swap(P,Q,t), link(Q,R,t), head(R,H,t).
next(P,H,t) :- link(P,R,t), not first(P,t), not second(P,t), head(R,H,t).

% The driver reads the new state.
#show next(P,Q) : next(P,Q,t).
