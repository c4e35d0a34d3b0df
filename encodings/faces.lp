% Faces of the planar map of the state at t-1 (crossing-states.md §1).
%
% Each segment P-Q has two darts: d(P,f) runs from P to Q along the rope,
% d(P,b) runs back from Q to P. A dart leaving a crossing is one of its four
% half-edges; their counter-clockwise order is fixed by the crossing's sign.
% A face is traced by reversing a dart and turning to the next half-edge
% counter-clockwise; bigons and triangles are faces of two and three darts.

#program base.

% Counter-clockwise order at a crossing: seen from the front, a + crossing has
% the upper part running left to right over a lower part running bottom to top.
ccw_order(1,over_out,under_out).  ccw_order(1,under_out,over_in).
ccw_order(1,over_in,under_in).    ccw_order(1,under_in,over_out).
ccw_order(-1,over_out,under_in).  ccw_order(-1,under_in,over_in).
ccw_order(-1,over_in,under_out).  ccw_order(-1,under_out,over_out).

#program step(t).

% Darts, with the vertices they leave and reach.
tail(d(P,f),V,t-1) :- segment(P,_,t-1), vertex(P,V).
head(d(P,f),V,t-1) :- segment(P,Q,t-1), vertex(Q,V).
tail(d(P,b),V,t-1) :- segment(P,Q,t-1), vertex(Q,V).
head(d(P,b),V,t-1) :- segment(P,_,t-1), vertex(P,V).
reverse(d(P,f),d(P,b),t-1) :- segment(P,_,t-1).
reverse(d(P,b),d(P,f),t-1) :- segment(P,_,t-1).

% The four half-edges at crossing C.
half_edge(C,over_out,d(p(C,u),f),t-1) :- present(C,t-1).
half_edge(C,over_in,d(P,b),t-1) :- segment(P,p(C,u),t-1).
half_edge(C,under_out,d(p(C,l),f),t-1) :- present(C,t-1).
half_edge(C,under_in,d(P,b),t-1) :- segment(P,p(C,l),t-1).

% Rotation: the next half-edge counter-clockwise; an end has only one.
turn(D,E,t-1) :- half_edge(C,A,D,t-1), half_edge(C,B,E,t-1), sign(C,S), ccw_order(S,A,B).
turn(d(el,f),d(el,f),t-1) :- segment(el,_,t-1).
turn(d(P,b),d(P,b),t-1) :- segment(P,er,t-1).

% Face tracing.
face_next(D,E,t-1) :- reverse(D,R,t-1), turn(R,E,t-1).

% A bigon is a face of two darts on two different segments.
bigon(d(P1,X1),d(P2,X2),t-1) :- face_next(d(P1,X1),d(P2,X2),t-1),
                               face_next(d(P2,X2),d(P1,X1),t-1), P1 != P2.

% A triangle is a face of three darts, named by its smallest dart F;
% it lists its corner crossings and its three segments.
triangle(F,t-1) :- face_next(F,D2,t-1), face_next(D2,D3,t-1), face_next(D3,F,t-1),
                   F < D2, F < D3, D2 != D3.
triangle_dart(F,F,t-1) :- triangle(F,t-1).
triangle_dart(F,D,t-1) :- triangle_dart(F,E,t-1), face_next(E,D,t-1), D != F.
corner(F,V,t-1) :- triangle_dart(F,D,t-1), tail(D,V,t-1).
side(F,P,t-1) :- triangle_dart(F,d(P,_),t-1).
