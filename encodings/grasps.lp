% Grasping points, approach sides and unit motions (paper, section IV).
%
% For every operation instance O applicable to a state S this file derives
% the grasps that can realize it:
%
%   candidate(O, g(Type, Target, Side, Motion), S)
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

% Each operation file says, for an instance O applicable to state S, which
% crossings form its region (region/3; the crossings it removes are in it)
% and how a hand can move it: move(O, Type, Target, Motion, S), with
% sweeps(O, Type, Target, Motion, S) when the other strands of the region
% pass the grasp point. A side of a bigon or triangle that the instance moves
% across the face is a region_segment(O, P, Q, Kind, S): its moves are given
% here, once for every such operation.

#defined region/3.
#defined region_segment/5.
#defined move/5.
#defined sweeps/5.
#defined excluded/3.
#defined co_excluded/3.
#defined knotting/0.
#defined report_grasps/0.
#defined excludes_grasps/0.

level(u,upper).  level(l,lower).
opposite(front,back).  opposite(back,front).

region(O,C,S) :- removes(O,C,S).

% ---- A side of the region's face moved across it (UO_II, AO_III).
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
move(O,b,seg(P,Q),across,S) :- region_segment(O,P,Q,_,S).
sweeps(O,b,seg(P,Q),across,S) :- region_segment(O,P,Q,_,S).
move(O,a,part(upper,seg(P,Q)),across,S) :- region_segment(O,P,Q,uu,S).
move(O,a,part(lower,seg(P,Q)),across,S) :- region_segment(O,P,Q,ll,S).
sweeps(O,a,part(upper,seg(P,Q)),across,S) :- region_segment(O,P,Q,uu,S).
sweeps(O,a,part(lower,seg(P,Q)),across,S) :- region_segment(O,P,Q,ll,S).
move(O,c,seg(A,P),across,S) :- region_segment(O,P,_,_,S), segment(A,P,S).
move(O,c,seg(Q,B),across,S) :- region_segment(O,_,Q,_,S), segment(Q,B,S).

% ---- How the held segment of a target lies in the region: pinned, the lower
% part at a crossing of the region at one of its ends (pressed onto the
% table); raised, the upper part there. Written out for each end of a
% segment and of a part, so that no atom names the ends apart. Only the
% targets whose lie can matter are looked at (held/3, below).
pinned(O,X,S) :- held(O,X,S), X = seg(p(C,l),_), region(O,C,S).
pinned(O,X,S) :- held(O,X,S), X = seg(_,p(C,l)), region(O,C,S).
pinned(O,X,S) :- held(O,X,S), X = part(_,seg(p(C,l),_)), region(O,C,S).
pinned(O,X,S) :- held(O,X,S), X = part(_,seg(_,p(C,l))), region(O,C,S).
raised(O,X,S) :- held(O,X,S), make_candidates, X = seg(p(C,u),_), region(O,C,S).
raised(O,X,S) :- held(O,X,S), make_candidates, X = seg(_,p(C,u)), region(O,C,S).
raised(O,X,S) :- held(O,X,S), make_candidates, X = part(_,seg(p(C,u),_)), region(O,C,S).
raised(O,X,S) :- held(O,X,S), make_candidates, X = part(_,seg(_,p(C,u))), region(O,C,S).

% ---- Reach (the front always, the back unless pinned) and collision (a
% motion that sweeps the other strands through the grasp point needs the
% gripper on the side they do not pass: front unless pinned, back unless
% raised) give the candidate grasps.
candidate(O,g(Ty,X,front,M),S) :- move(O,Ty,X,M,S), make_candidates, not sweeps(O,Ty,X,M,S).
candidate(O,g(Ty,X,front,M),S) :- move(O,Ty,X,M,S), make_candidates, sweeps(O,Ty,X,M,S), not pinned(O,X,S).
candidate(O,g(Ty,X,back,M),S) :- move(O,Ty,X,M,S), make_candidates, not sweeps(O,Ty,X,M,S), not pinned(O,X,S).
candidate(O,g(Ty,X,back,M),S) :- move(O,Ty,X,M,S), make_candidates, sweeps(O,Ty,X,M,S), not pinned(O,X,S), not raised(O,X,S).

% ---- Grasps: the candidates that no constraint file excludes (one hand,
% fixed ends). An operation needs at least one. Shown to the driver only
% when it asks (report_grasps), a grasp allowed from both sides once, as
% `either`.
graspable(O,S) :- candidate(O,G,S), not excluded(O,G,S).
blocked(O,S) :- applicable(O,S), not knotting, not graspable(O,S).
allowed(O,G,S) :- report_grasps, candidate(O,G,S), not excluded(O,G,S).
grasp(O,g(Ty,X,either,M),S) :- allowed(O,g(Ty,X,front,M),S), allowed(O,g(Ty,X,back,M),S).
grasp(O,g(Ty,X,Sd,M),S) :- allowed(O,g(Ty,X,Sd,M),S), opposite(Sd,Sd2), not allowed(O,g(Ty,X,Sd2,M),S).

% ---- The candidates are made only where they can change anything: when
% the grasps are reported, or when a file may exclude one and an instance
% is blocked without a grasp (not in a knotting search, where the CO
% inverse needs the grasp). A file that excludes grasps says
% `excludes_grasps` (fixed_ends.lp, one_hand.lp; the driver says it for the
% user's own files). Otherwise an instance has a grasp exactly when it has a
% candidate: its front one, when a move sweeps nothing through the grasp
% point (free/2) or when the held segment is not pinned. Decided from the
% moves alone, the targets' lie looked at only for the sweeping moves of an
% instance that has no free one.
make_candidates :- report_grasps.
make_candidates :- excludes_grasps, not knotting.
held(O,X,S) :- move(O,_,X,_,S), make_candidates.
held(O,X,S) :- sweeps(O,_,X,_,S), not free(O,S), not make_candidates, not knotting.
free(O,S) :- move(O,Ty,X,M,S), not sweeps(O,Ty,X,M,S), not make_candidates, not knotting.
graspable(O,S) :- free(O,S).
graspable(O,S) :- move(O,Ty,X,M,S), sweeps(O,Ty,X,M,S), not free(O,S), not pinned(O,X,S), not make_candidates, not knotting.

% ---- The inverse step (knotting, section V and Fig. 6(a)): the CO inverse of
% O acts on the successor and recreates the crossings O removes. For each of
% them the hand grasps, from the front, the dividing point D_C^u (the point
% that becomes the upper passage of C) and lays it across D_C^l so that the
% new crossing has C's sign: lay(O, From, Onto, Sign, S). This is the upper
% part for the up-end (a-1) and for the down-end crossing (a-2) alike. In a
% knotting search (the driver says `knotting`) the step is executed as its CO
% inverse, so it is that inverse that needs a grasp.
co_candidate(O,g(b,point(C,u),front,across),S) :- removes(O,C,S), knotting.
co_candidate(O,g(b,point(C,u),front,across),S) :- removes(O,C,S), report_grasps.
co_grasp(O,G,S) :- co_candidate(O,G,S), not co_excluded(O,G,S).
blocked(O,S) :- applicable(O,S), knotting, not co_grasp(O,_,S).
lay(O,point(C,u),point(C,l),G,S) :- report_grasps, removes(O,C,S), sign(C,G).

#show grasp(O,S,G) : grasp(O,G,S), successor(O,S).
#show co_grasp(O,S,G) : co_grasp(O,G,S), successor(O,S), report_grasps.
#show lay(O,S,X,Y,G) : lay(O,X,Y,G,S), successor(O,S).
