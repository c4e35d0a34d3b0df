% UO_II(i,j): Reidemeister move II undone. Crossings i and j of opposite
% signs are joined by two segments, one uu and one ll, that bound a bigon:
% one strand lies over the other twice, and sliding it off removes both.

operation(uo_ii, co_ii, 1).  % name, inverse, place in the successor order

applicable(uo_ii(I,J),S) :- bigon(d(p(I,u),_),d(P,_),S), segment(p(I,u),p(J,u),S), kind(P,ll,S),
    I < J, sign(I,G), sign(J,-G).
applicable(uo_ii(I,J),S) :- bigon(d(p(J,u),_),d(P,_),S), segment(p(J,u),p(I,u),S), kind(P,ll,S),
    I < J, sign(I,G), sign(J,-G).
removes(uo_ii(I,J),(I;J),S) :- applicable(uo_ii(I,J),S).

% The hand moves a side of the bigon across it (grasps.lp): the sides are the
% uu and ll segments joining i and j.
region_segment(uo_ii(I,J),p(I,X),p(J,X),K,S) :- applicable(uo_ii(I,J),S), segment(p(I,X),p(J,X),S), kind(p(I,X),K,S).
region_segment(uo_ii(I,J),p(J,X),p(I,X),K,S) :- applicable(uo_ii(I,J),S), segment(p(J,X),p(I,X),S), kind(p(J,X),K,S).
