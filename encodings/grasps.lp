% Grasping points, approach sides and unit motions (paper, section IV).
%
% For every applicable operation instance O at step t (acting on the state at
% t-1) this file derives the grasps that can realize it:
%
%   candidate(O, g(Type, Target, Side, Motion), t)
%
%   Type    b  the target segment itself (the segment whose adjacent crossing
%              points the operation removes or moves),
%           c  a segment adjoining the target segment along the rope,
%           a  the whole upper or lower part of the crossing region, moved as
%              a rigid body.
%   Target  seg(P,Q)               the segment from P to Q (segment/3; el/er
%                                  for terminal segments), held at its midpoint;
%           part(Level, seg(P,Q))  Level = upper | lower: the part of the
%                                  crossing region, held on its segment P-Q.
%           A crossing point is never grasped: two parts overlap there.
%   Side    front | back (a candidate names one side; grasp/3 below merges
%           the two into `either` when both are allowed).
%   Motion  along  translation parallel to the rope axis at the grasp point,
%           across translation perpendicular to it (in or out of the table),
%           twist  rotation about the axis,
%           swing  rotation about a line perpendicular to the axis.
%
% The physical reading: the rope lies on the table, which is the projection
% plane; the camera and the hand are on the front side (above). Two rules
% decide the side, and they are the whole of the side geometry:
%
%   reach      the front side of a segment is always reachable. Its back side
%              is reachable only when nothing presses it onto the table: a
%              segment that is the lower part at a crossing of the region is
%              pinned under the other strand and fingers cannot get under it.
%   collision  the gripper occupies the half-space of its approach side at
%              the grasp point. When the motion makes the other strand(s) of
%              the region pass the grasp point (they sweep through the held
%              segment in projection), the gripper must be on the side away
%              from them: front if they pass beneath (the held segment is never
%              lower in the region), back if they pass above (never upper).
%
% Hence the paper's example (Fig. 2(d-2)): UO_IV cannot be done by grasping the
% terminal segment from the back. If the terminal segment is the lower part,
% it is pinned (reach); if it is the upper part, the other strand passes
% beneath the grasp point while the end is drawn through the crossing
% (collision). The grasp position along the segment is always the midpoint.
%
% Twist is never needed: turning a segment about its own axis does not move
% it in projection, so it changes no crossing by itself.

#program base.

level(u,upper).  level(l,lower).
opposite(front,back).  opposite(back,front).

#program step(t).

#defined removes/3.
#defined valid_triangle/2.
#defined excluded/3.

% ---- The crossing region: the crossings the operation removes or permutes.
region(O,C,t) :- applicable(O,t), removes(O,C,t).
region(ao_iii(I,J,K),(I;J;K),t) :- applicable(ao_iii(I,J,K),t).

% ---- UO_I(C): the kink segment joins the two passages of C.
% b, swing: grasp the loop at its midpoint and turn it over about the line
%   through the crossing perpendicular to the loop there; the two legs change
%   sides and the crossing opens into a bend (the writhe goes into twist).
% c, along: pull a tail (the segment entering or leaving the kink) along its
%   axis away from the crossing; the loop runs out through the crossing.
% a: none. Both parts of a kink belong to the loop, so neither can move as a
%   rigid body without carrying the other along (that is the b motion).
kink(uo_i(C),P,Q,t) :- applicable(uo_i(C),t), segment(P,Q,t-1), P = p(C,_), Q = p(C,_).
move(O,b,seg(P,Q),swing,t) :- kink(O,P,Q,t).
move(O,c,seg(A,P),along,t) :- kink(O,P,_,t), segment(A,P,t-1).
move(O,c,seg(Q,B),along,t) :- kink(O,_,Q,t), segment(Q,B,t-1).

% ---- UO_II(I,J) and AO_III(I,J,K): the region segments are the two sides
% of the bigon (one uu, one ll) or the three sides of the triangle (uu, ll,
% mixed); each joins two crossings of the region.
region_segment(uo_ii(I,J),P,Q,K,t) :- applicable(uo_ii(I,J),t), segment(P,Q,t-1), kind(P,K,t-1),
    K != mixed, P = p(V,_), Q = p(W,_), region(uo_ii(I,J),V,t), region(uo_ii(I,J),W,t), V != W.
region_segment(ao_iii(I,J,K),P,Q,Kd,t) :- applicable(ao_iii(I,J,K),t), valid_triangle(F,t-1),
    corner(F,I,t-1), corner(F,J,t-1), corner(F,K,t-1), side(F,P,t-1), segment(P,Q,t-1), kind(P,Kd,t-1).
% b, across: move a region segment across the other side of the bigon or
%   across the opposite corner of the triangle. The other strands pass the
%   grasp point, so only a segment they all pass on one side can be moved:
%   the uu segment from the front (reach and collision refuse the rest).
% a, across: the upper part (the strand over the region, held on its uu
%   segment) or the lower part (held on its ll segment) carried across as a
%   rigid body; the other strands pass its grasp point as for b.
% c, across: drag a segment adjoining a region segment sideways; the region
%   segment follows and the crossings slide into the region, away from the
%   grasp point, so nothing passes it.
move(O,b,seg(P,Q),across,t) :- region_segment(O,P,Q,_,t).
move(O,a,part(upper,seg(P,Q)),across,t) :- region_segment(O,P,Q,uu,t).
move(O,a,part(lower,seg(P,Q)),across,t) :- region_segment(O,P,Q,ll,t).
sweeps(O,b,seg(P,Q),across,t) :- region_segment(O,P,Q,_,t).
sweeps(O,a,part(L,seg(P,Q)),across,t) :- move(O,a,part(L,seg(P,Q)),across,t), region_segment(O,P,Q,_,t).
move(O,c,seg(A,P),across,t) :- region_segment(O,P,_,_,t), segment(A,P,t-1).
move(O,c,seg(Q,B),across,t) :- region_segment(O,_,Q,_,t), segment(Q,B,t-1).

% ---- UO_IV(C,End): the terminal segment runs from the end to crossing C.
% b, along: draw the terminal segment along its axis through the crossing
%   until the end slips out; the other strand passes the grasp point.
% c, along: pull the one segment adjoining the terminal segment (its
%   continuation beyond C) away from the crossing; the end follows through
%   the crossing and nothing passes the grasp point.
% a, across: carry the other strand at C (the other part of the crossing,
%   held on either of its segments next to C) as a rigid body across the
%   terminal segment towards the end until the end is free; the end passes
%   through the crossing, not through the grasp point. (The part that holds
%   the terminal segment, moved rigidly, is the b motion.)
terminal(uo_iv(C,left),el,P,p(C,Y),t) :- applicable(uo_iv(C,left),t), segment(el,P,t-1),
    P = p(C,X), level(X,_), level(Y,_), X != Y.
terminal(uo_iv(C,right),P,er,p(C,Y),t) :- applicable(uo_iv(C,right),t), segment(P,er,t-1),
    P = p(C,X), level(X,_), level(Y,_), X != Y.
move(O,b,seg(P,Q),along,t) :- terminal(O,P,Q,_,t).
sweeps(O,b,seg(P,Q),along,t) :- terminal(O,P,Q,_,t).
move(O,c,seg(Q,R),along,t) :- terminal(O,el,Q,_,t), segment(Q,R,t-1).
move(O,c,seg(R,P),along,t) :- terminal(O,P,er,_,t), segment(R,P,t-1).
move(O,a,part(L,seg(A,D)),across,t) :- terminal(O,_,_,D,t), D = p(_,Y), level(Y,L), segment(A,D,t-1).
move(O,a,part(L,seg(D,B)),across,t) :- terminal(O,_,_,D,t), D = p(_,Y), level(Y,L), segment(D,B,t-1).

% ---- The held segment of a target, and how it lies in the region.
held(O,seg(P,Q),P,Q,t) :- move(O,_,seg(P,Q),_,t).
held(O,part(L,seg(P,Q)),P,Q,t) :- move(O,_,part(L,seg(P,Q)),_,t).
held_end(O,X,E,t) :- held(O,X,E,_,t).
held_end(O,X,E,t) :- held(O,X,_,E,t).
% pinned: lower part at a crossing of the region (pressed onto the table);
% raised: upper part at a crossing of the region.
pinned(O,X,t) :- held_end(O,X,p(C,l),t), region(O,C,t).
raised(O,X,t) :- held_end(O,X,p(C,u),t), region(O,C,t).

% ---- Reach: the front always; the back unless the segment is pinned.
reach(O,X,front,t) :- held(O,X,_,_,t).
reach(O,X,back,t) :- held(O,X,_,_,t), not pinned(O,X,t).

% ---- Collision: a motion that sweeps the other strands through the grasp
% point needs the gripper on the side they do not pass.
clear(O,Ty,X,M,front,t) :- move(O,Ty,X,M,t), not sweeps(O,Ty,X,M,t).
clear(O,Ty,X,M,back,t) :- move(O,Ty,X,M,t), not sweeps(O,Ty,X,M,t).
clear(O,Ty,X,M,front,t) :- sweeps(O,Ty,X,M,t), not pinned(O,X,t).
clear(O,Ty,X,M,back,t) :- sweeps(O,Ty,X,M,t), not raised(O,X,t).

candidate(O,g(Ty,X,S,M),t) :- clear(O,Ty,X,M,S,t), reach(O,X,S,t).
holds(O,g(Ty,X,S,M),P,Q,t) :- candidate(O,g(Ty,X,S,M),t), held(O,X,P,Q,t).

% ---- Grasps: the candidates that no constraint file excludes (one hand,
% fixed ends). A grasp allowed from both sides is shown once, as `either`.
% An operation needs at least one grasp.
allowed(O,G,t) :- candidate(O,G,t), not excluded(O,G,t).
grasp(O,g(Ty,X,either,M),t) :- allowed(O,g(Ty,X,front,M),t), allowed(O,g(Ty,X,back,M),t).
grasp(O,g(Ty,X,S,M),t) :- allowed(O,g(Ty,X,S,M),t), opposite(S,S2), not allowed(O,g(Ty,X,S2,M),t).
:- occ(O,t), not knotting, not grasp(O,_,t).

% ---- The inverse step (knotting, section V and Fig. 6(a)): the CO inverse of
% O acts on the state at t and recreates the crossings O removes. For each of
% them the hand grasps, from the front, the dividing point D_C^u (the point
% that becomes the upper passage of C) and lays it across D_C^l so that the
% new crossing has C's sign: lay(O, From, Onto, Sign, t). This is the upper
% part for the up-end (a-1) and for the down-end crossing (a-2) alike.
co_candidate(O,g(b,point(C,u),front,across),t) :- applicable(O,t), removes(O,C,t).
lay(O,point(C,u),point(C,l),S,t) :- applicable(O,t), removes(O,C,t), sign(C,S).
#defined co_excluded/3.
co_grasp(O,G,t) :- co_candidate(O,G,t), not co_excluded(O,G,t).
% In a knotting search (the driver says `knotting`) the step is executed as
% its CO inverse, so it is that inverse that needs a grasp.
#defined knotting/0.
:- occ(O,t), knotting, not co_grasp(O,_,t).

#show grasp(O,G) : grasp(O,G,t), occ(O,t).
#show co_grasp(O,G) : co_grasp(O,G,t), occ(O,t).
#show lay(O,X,Y,S) : lay(O,X,Y,S,t), occ(O,t).
