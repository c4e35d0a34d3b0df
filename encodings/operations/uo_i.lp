% UO_I(i): Reidemeister move I undone. The two symbols of crossing i are
% adjacent, so the segment between them is a kink; pulling it straight
% removes crossing i.

#program step(t).

applicable(uo_i(C),t) :- segment(p(C,u),p(C,l),t-1).
applicable(uo_i(C),t) :- segment(p(C,l),p(C,u),t-1).
removes(uo_i(C),C,t) :- applicable(uo_i(C),t).
