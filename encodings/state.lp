% The crossing states of a batch (crossing-states.md §1), each named by an id S.
%
% The rope is a path from the left end el through its passages to the right
% end er. A passage is p(C,u), the upper part of crossing C, or p(C,l), its
% lower part. Signs belong to crossings and never change: sign(C,G) with G = 1
% (right-hand helix) or -1. The driver gives the signs and, for each state S,
% its path as codes: path(S,A,B) says that B follows A (0 is el, 1 is er, 2C is
% p(C,u), 2C+1 is p(C,l)). Every rule speaks of one state S; an operation
% instance O applicable to S yields one successor, kept apart from the others
% by O (no choice: one answer holds every successor of every state).

#defined removes/3.
#defined swaps/4.

code(0,el).  code(1,er).
code(2*C,p(C,u)) :- sign(C,_).
code(2*C+1,p(C,l)) :- sign(C,_).
crossing(C) :- sign(C,_).
vertex(p(C,u),C) :- crossing(C).
vertex(p(C,l),C) :- crossing(C).
vertex(el,el).
vertex(er,er).
upper(p(C,u)) :- crossing(C).
lower(p(C,l)) :- crossing(C).
other(u,l).  other(l,u).

% A segment is named by the passage (or el) it starts from. Its kind:
% uu when both symbols are upper parts, ll when both are lower, else mixed.
segment(P,Q,S) :- path(S,A,B), code(A,P), code(B,Q).
kind(P,uu,S) :- segment(P,Q,S), upper(P), upper(Q).
kind(P,ll,S) :- segment(P,Q,S), lower(P), lower(Q).
kind(P,mixed,S) :- segment(P,Q,S), not kind(P,uu,S), not kind(P,ll,S).

% ---- The successor of S by O: only the links that differ from S are derived
% (relink/4); every other symbol keeps its successor. Each operation file
% says which crossings an instance removes and which segments' two symbols it
% swaps.
gone(p(C,u),O,S) :- removes(O,C,S).
gone(p(C,l),O,S) :- removes(O,C,S).

% Removal: a kept symbol before a gone one links to the next kept one.
skip(P,Q,O,S) :- gone(Q,O,S), segment(P,Q,S), not gone(P,O,S).
skip(P,R,O,S) :- skip(P,Q,O,S), gone(Q,O,S), segment(Q,R,S).
link(P,Q,O,S) :- skip(P,Q,O,S), not gone(Q,O,S).

% Swapping the symbols of segment P-Q: the block P Q becomes Q P, between the
% kept symbols before P and after Q (a neighbouring swapped block leads with
% its second symbol). first/2 and second/2 are asked only of the symbols
% next to a block, moved/3 only of the symbols a removal relinks.
before(A,P,O,S) :- swaps(O,P,_,S), segment(A,P,S), not gone(A,O,S).
before(A,P,O,S) :- swaps(O,P,_,S), link(A,P,O,S).
beyond(Q,R,O,S) :- swaps(O,_,Q,S), segment(Q,R,S), not gone(R,O,S).
beyond(Q,R,O,S) :- swaps(O,_,Q,S), link(Q,R,O,S).
first(R,O,S) :- beyond(_,R,O,S), swaps(O,R,_,S).
second(A,O,S) :- before(A,_,O,S), swaps(O,_,A,S).
moved(P,O,S) :- link(P,_,O,S), swaps(O,P,_,S).
moved(Q,O,S) :- link(Q,_,O,S), swaps(O,_,Q,S).
moved(A,O,S) :- link(A,_,O,S), before(A,_,O,S).

relink(Q,P,O,S) :- swaps(O,P,Q,S).
relink(P,H,O,S) :- swaps(O,P,Q,S), beyond(Q,R,O,S), swaps(O,R,H,S).
relink(P,R,O,S) :- swaps(O,P,Q,S), beyond(Q,R,O,S), not first(R,O,S).
relink(A,Q,O,S) :- swaps(O,P,Q,S), before(A,P,O,S), not second(A,O,S).
relink(P,Q,O,S) :- link(P,Q,O,S), not moved(P,O,S).
