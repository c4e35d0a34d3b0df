% AO_III(i,j,k): Reidemeister move III. Crossings i, j, k bound a triangular
% face whose sides are one uu segment (the strand over both others), one ll
% segment (the strand under both) and one mixed segment; sliding a strand
% across the opposite crossing swaps the order of the two symbols on every
% side. Signs and upper/lower parts stay with their symbols.

#program step(t).

valid_triangle(F,t-1) :- triangle(F,t-1), crossing(V) : corner(F,V,t-1);
    side(F,A,t-1), kind(A,uu,t-1); side(F,B,t-1), kind(B,ll,t-1);
    side(F,M,t-1), kind(M,mixed,t-1).
applicable(ao_iii(I,J,K),t) :- valid_triangle(F,t-1),
    corner(F,I,t-1), corner(F,J,t-1), corner(F,K,t-1), I < J, J < K.
swaps(ao_iii(I,J,K),P,Q,t) :- applicable(ao_iii(I,J,K),t), valid_triangle(F,t-1),
    corner(F,I,t-1), corner(F,J,t-1), corner(F,K,t-1), side(F,P,t-1), segment(P,Q,t-1).
