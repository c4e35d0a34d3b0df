% Faces of the planar map of each state (crossing-states.md §1).
%
% Each segment P-Q has two darts: d(P,f) runs from P to Q along the rope,
% d(P,b) runs back from Q to P. A face is traced by reversing a dart and
% turning to the next half-edge counter-clockwise at the vertex it reaches.
% Seen from the front, the counter-clockwise order at a crossing is
%   sign +1: over-out, under-out, over-in, under-in;
%   sign -1: over-out, under-in, over-in, under-out,
% where over-out is d(p(C,u),f), under-out d(p(C,l),f), over-in d(R,b) for the
% segment R reaching p(C,u), under-in d(R,b) for the one reaching p(C,l).
% face_next/3 is that rule written out for each way a dart can arrive, so a
% state costs two atoms a segment; bigons and triangles are faces of two and
% three darts.

% Arriving forwards at the upper passage of C (reversed: over-in).
face_next(d(P,f),d(R,b),S) :- segment(P,p(C,u),S), sign(C,1), segment(R,p(C,l),S).
face_next(d(P,f),d(p(C,l),f),S) :- segment(P,p(C,u),S), sign(C,-1).
% Arriving forwards at the lower passage (reversed: under-in).
face_next(d(P,f),d(p(C,u),f),S) :- segment(P,p(C,l),S), sign(C,1).
face_next(d(P,f),d(R,b),S) :- segment(P,p(C,l),S), sign(C,-1), segment(R,p(C,u),S).
% Arriving backwards at the upper passage (reversed: over-out).
face_next(d(p(C,u),b),d(p(C,l),f),S) :- segment(p(C,u),_,S), sign(C,1).
face_next(d(p(C,u),b),d(R,b),S) :- segment(p(C,u),_,S), sign(C,-1), segment(R,p(C,l),S).
% Arriving backwards at the lower passage (reversed: under-out).
face_next(d(p(C,l),b),d(R,b),S) :- segment(p(C,l),_,S), sign(C,1), segment(R,p(C,u),S).
face_next(d(p(C,l),b),d(p(C,u),f),S) :- segment(p(C,l),_,S), sign(C,-1).
% An end has one half-edge: a dart reaching it turns back along its segment.
face_next(d(P,f),d(P,b),S) :- segment(P,er,S).
face_next(d(el,b),d(el,f),S) :- segment(el,_,S).

% A bigon is a face of two darts on two different segments.
bigon(d(P1,X1),d(P2,X2),S) :- face_next(d(P1,X1),d(P2,X2),S), face_next(d(P2,X2),d(P1,X1),S), P1 != P2.

% A triangle is a face of three darts, named by its smallest dart F;
% it lists its corners (the vertices its darts leave) and its three segments.
triangle(F,D2,D3,S) :- face_next(F,D2,S), face_next(D2,D3,S), face_next(D3,F,S), F < D2, F < D3.
triangle_dart(F,F,S) :- triangle(F,_,_,S).
triangle_dart(F,D,S) :- triangle(F,D,_,S).
triangle_dart(F,D,S) :- triangle(F,_,D,S).
corner(F,V,S) :- triangle_dart(F,d(P,f),S), vertex(P,V).
corner(F,V,S) :- triangle_dart(F,d(P,b),S), segment(P,Q,S), vertex(Q,V).
side(F,P,S) :- triangle_dart(F,d(P,_),S).
