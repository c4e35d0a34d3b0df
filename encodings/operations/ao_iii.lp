% AO_III(i,j,k): Reidemeister move III. Crossings i, j, k bound a triangular
% face whose sides are one uu segment (the strand over both others), one ll
% segment (the strand under both) and one mixed segment; sliding a strand
% across the opposite crossing swaps the order of the two symbols on every
% side. Signs and upper/lower parts stay with their symbols.

operation(ao_iii, ao_iii, 4).  % name, inverse, place in the successor order

% Three sides of three kinds are three segments, so no corner is an end (a
% face reaches an end along both darts of its terminal segment).
valid_triangle(F,S) :- triangle(F,_,_,S), side(F,A,S), kind(A,uu,S); side(F,B,S), kind(B,ll,S); side(F,M,S), kind(M,mixed,S).
triangle_of(ao_iii(I,J,K),F,S) :- valid_triangle(F,S), corner(F,I,S), corner(F,J,S), corner(F,K,S), I < J, J < K.
applicable(O,S) :- triangle_of(O,_,S).
swaps(O,P,Q,S) :- triangle_of(O,F,S), side(F,P,S), segment(P,Q,S).

% The hand moves a side of the triangle across the opposite corner (grasps.lp).
region(ao_iii(I,J,K),(I;J;K),S) :- applicable(ao_iii(I,J,K),S).
region_segment(O,P,Q,K,S) :- swaps(O,P,Q,S), kind(P,K,S).
