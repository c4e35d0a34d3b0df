% UO_IV(i,End): the endpoint move undone. Crossing i is the first one met
% from the left end or the last one before the right end; pulling that end
% out through the crossing removes it. The end used is part of the step.

#program step(t).

applicable(uo_iv(C,left),t) :- segment(el,p(C,_),t-1).
applicable(uo_iv(C,right),t) :- segment(p(C,_),er,t-1).
removes(uo_iv(C,E),C,t) :- applicable(uo_iv(C,E),t).
