% UO_II(i,j): Reidemeister move II undone. Crossings i and j of opposite
% signs are joined by two segments, one uu and one ll, that bound a bigon:
% one strand lies over the other twice, and sliding it off removes both.

#program step(t).

applicable(uo_ii(I,J),t) :-
    bigon(d(P1,X1),d(P2,X2),t-1), tail(d(P1,X1),I,t-1), head(d(P1,X1),J,t-1), I < J,
    crossing(I), crossing(J), kind(P1,uu,t-1), kind(P2,ll,t-1), sign(I,S), sign(J,-S).
applicable(uo_ii(I,J),t) :-
    bigon(d(P1,X1),d(P2,X2),t-1), tail(d(P1,X1),I,t-1), head(d(P1,X1),J,t-1), I < J,
    crossing(I), crossing(J), kind(P1,ll,t-1), kind(P2,uu,t-1), sign(I,S), sign(J,-S).
removes(uo_ii(I,J),I,t) :- applicable(uo_ii(I,J),t).
removes(uo_ii(I,J),J,t) :- applicable(uo_ii(I,J),t).
