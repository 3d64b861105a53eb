"""Capsules and their contacts, batched over frames (pure geometry, numpy; no skeleton, no MMS).

A capsule is a segment with a radius: every point within `radius` of the segment a-b. Capsule sets
are arrays: `a`, `b` (..., n, 3) and `radius` (n,); the leading axes are frames.

API
---
`closest_points(p0, p1, q0, q1) -> (s, t, cp, cq)`
    Closest points between segments p0-p1 and q0-q1 (broadcast over leading axes): parameters s, t in
    [0, 1] and the points cp = p0 + s (p1 - p0), cq = q0 + t (q1 - q0). Degenerate segments (points)
    are handled.
`Capsules(a, b, radius)`: a capsule set; `.select(frames)`, `.shifted(offset)`.
`contacts(A, B) -> Contact`
    The pairs (A_i, B_j) that may touch, per frame (only pairs whose bounding spheres meet): `depth`
    = how far they overlap (radius sum minus the distance of the
    segments; > 0 is penetration, <= 0 a gap), `normal` the unit direction in which A_i must move to
    leave B_j the shortest way (from B's closest point to A's). `Contact.deepest()` -> (depth (T,),
    normal (T, 3)) of each frame's deepest pair (-inf where nothing is near).
`separation(A, B) -> (T, 3)`
    A translation per frame that moves the whole set A out of B the short way (zero where they do
    not overlap), or only back to a per-frame `allowance` of overlap. Move A by half of it and B by
    minus half to part both.
`bounding_spheres(C) -> (centre (T, 3), radius (T,))`: a sphere holding every capsule of a set.
`near(A, B, margin=0) -> (T,) bool`: frames where some capsule of B comes within `margin` of A's
    bounding sphere: the cheap test before the pairwise one. `point_gaps(p, C)`: points against
    capsules.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

_EPS = 1e-12


def _dot(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return np.einsum("...i,...i->...", u, v)


def closest_points(p0: np.ndarray, p1: np.ndarray, q0: np.ndarray, q1: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Closest points of segments p0-p1 and q0-q1, batched (see the module docstring)."""
    d1, d2, r = p1 - p0, q1 - q0, p0 - q0
    a, e, f = _dot(d1, d1), _dot(d2, d2), _dot(d2, r)
    c, b = _dot(d1, r), _dot(d1, d2)
    a_ok, e_ok = a > _EPS, e > _EPS
    denom = a * e - b * b
    safe_a, safe_e = np.where(a_ok, a, 1.0), np.where(e_ok, e, 1.0)
    # s on the infinite lines (parallel lines: any s; take 0), clamped, then t for that s
    crossing = denom > _EPS * np.maximum(a * e, _EPS)
    s = np.where(crossing, (b * f - c * e) / np.where(denom > 0, denom, 1.0), 0.0)
    s = np.clip(s, 0.0, 1.0)
    t = (b * s + f) / safe_e
    # t outside [0, 1]: clamp it and recompute s for the clamped t
    t_lo, t_hi = t < 0.0, t > 1.0
    s = np.where(t_lo, np.clip(-c / safe_a, 0.0, 1.0), s)
    s = np.where(t_hi, np.clip((b - c) / safe_a, 0.0, 1.0), s)
    t = np.clip(t, 0.0, 1.0)
    # degenerate segments: a point against a segment, or two points
    s = np.where(a_ok, s, 0.0)
    t = np.where(a_ok, t, np.clip(f / safe_e, 0.0, 1.0))
    t = np.where(e_ok, t, 0.0)
    s = np.where(a_ok & ~e_ok, np.clip(-c / safe_a, 0.0, 1.0), s)
    cp = p0 + s[..., None] * d1
    cq = q0 + t[..., None] * d2
    return s, t, cp, cq


@dataclass(frozen=True)
class Capsules:
    """A set of n capsules per frame: segments a-b (T, n, 3) with radii (n,). `groups` (n,), optional,
    puts neighbouring capsules together (e.g. one finger's three): groups whose bounding spheres
    stay apart are not looked into, which saves most of the pairs of two hands side by side."""

    a: np.ndarray
    b: np.ndarray
    radius: np.ndarray
    groups: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.a.shape != self.b.shape or self.a.shape[-1] != 3:
            raise ValueError("capsule ends must be arrays (..., n, 3) of the same shape")
        if np.shape(self.radius) != self.a.shape[-2:-1]:
            raise ValueError("one radius per capsule")

    @property
    def count(self) -> int:
        return int(self.a.shape[-2])

    def select(self, frames: np.ndarray) -> Capsules:
        return Capsules(self.a[frames], self.b[frames], self.radius, self.groups)

    def shifted(self, offset: np.ndarray) -> Capsules:
        """Every capsule of frame k moved by offset[k] (T, 3)."""
        o = np.asarray(offset, float)[..., None, :]
        return Capsules(self.a + o, self.b + o, self.radius, self.groups)

    def spheres(self) -> tuple[np.ndarray, np.ndarray]:
        """A sphere around each capsule: centre (T, n, 3), radius (T, n)."""
        return 0.5 * (self.a + self.b), 0.5 * np.linalg.norm(self.b - self.a, axis=-1) + self.radius

    def group_spheres(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Group ids (g,), and a sphere around each group: centre (T, g, 3), radius (T, g). The
        capsules of a group must be contiguous (sorted by group)."""
        starts = np.flatnonzero(np.r_[True, self.groups[1:] != self.groups[:-1]])
        ids = self.groups[starts]
        if len(np.unique(ids)) != len(ids):
            raise ValueError("the capsules of a group must be contiguous")
        counts = np.diff(np.r_[starts, len(self.groups)])
        centre, radius = self.spheres()
        gc = np.add.reduceat(centre, starts, axis=-2) / counts[:, None]
        dist = np.linalg.norm(centre - np.repeat(gc, counts, axis=-2), axis=-1) + radius
        return ids, gc, np.maximum.reduceat(dist, starts, axis=-1)


@dataclass(frozen=True)
class Contact:
    """The capsule pairs (A_i, B_j) of each frame that come near at all, flattened: frame index
    `frame`, capsule indices `i`, `j`, `depth` (> 0 penetrating) and the unit `normal` moving A_i out
    of B_j (from B's closest point to A's). Pairs too far apart to touch are left out."""

    frames: int
    frame: np.ndarray
    i: np.ndarray
    j: np.ndarray
    depth: np.ndarray
    normal: np.ndarray

    def per_frame_max(self, values: np.ndarray) -> np.ndarray:
        """The largest of `values` (one per pair) in each frame (-inf where no pair)."""
        return _frame_max(self.frame, values, self.frames)

    def deepest(self) -> tuple[np.ndarray, np.ndarray]:
        """Depth (T,) and normal (T, 3) of each frame's deepest pair (-inf and 0 where none)."""
        depth = self.per_frame_max(self.depth)
        normal = np.zeros((self.frames, 3))
        if len(self.depth):
            order = np.lexsort((self.depth, self.frame))  # per frame, deepest last
            last = order[np.r_[self.frame[order][1:] != self.frame[order][:-1], True]]
            normal[self.frame[last]] = self.normal[last]
        return depth, normal


def _frame_max(frame: np.ndarray, values: np.ndarray, frames: int) -> np.ndarray:
    """Per frame the largest of `values` (frame indices sorted ascending; -inf where none)."""
    out = np.full(frames, -np.inf)
    if len(frame):
        starts = np.flatnonzero(np.r_[True, frame[1:] != frame[:-1]])
        out[frame[starts]] = np.maximum.reduceat(values, starts)
    return out


class _Pairs:
    """Enumerated capsule pairs (their segments and radius sums gathered once), measured again and
    again with the first set moved: the inner loop of `separation`."""

    def __init__(self, A: Capsules, B: Capsules, c: Contact) -> None:
        self.frames = c.frames
        self.frame = c.frame
        self.pa, self.pb = A.a[c.frame, c.i], A.b[c.frame, c.i]
        self.qa, self.qb = B.a[c.frame, c.j], B.b[c.frame, c.j]
        self.rsum = A.radius[c.i] + B.radius[c.j]
        self.normal = c.normal

    def need(self, u: np.ndarray, t: np.ndarray, todo: np.ndarray, tolerance: float,
             allowance: np.ndarray | None = None) -> np.ndarray:
        """Per frame the Newton step along u (n, 3) from t (n,) that brings every pair overlapping
        by more than the frame's `allowance` (n,; default 0) back to it (0 where none does), only in
        the frames `todo`."""
        sel = np.zeros(self.frames, bool)
        sel[todo] = True
        k = np.flatnonzero(sel[self.frame])
        f = self.frame[k]
        o = u[f] * t[f, None]
        _, _, cp, cq = closest_points(self.pa[k] + o, self.pb[k] + o, self.qa[k], self.qb[k])
        gap = cp - cq
        dist = np.linalg.norm(gap, axis=-1)
        depth = self.rsum[k] - dist
        if allowance is not None:
            depth = depth - allowance[f]
        normal = np.where((dist > 1e-9)[:, None], gap / np.maximum(dist, 1e-12)[:, None], self.normal[k])
        opens = np.maximum(np.sum(normal * u[f], axis=-1), 0.05)
        return np.maximum(_frame_max(f, np.where(depth > tolerance, depth / opens, 0.0), self.frames), 0.0)


def contacts(A: Capsules, B: Capsules, margin: float | np.ndarray = 0.0) -> Contact:
    """The pairs of A's and B's capsules per frame that may touch (module docstring): a pair is
    measured only where the spheres around its two capsules meet, so two hands side by side cost a
    few pairs, not all n x m. `margin` (scalar or (T,)) keeps pairs that far apart too (those a move
    of up to `margin` could bring into contact, for `separation` to measure again). Where two
    segments cross exactly, the normal points from B's centre to A's."""
    T = A.a.shape[0]
    m = np.broadcast_to(np.asarray(margin, float), (T,))
    # each capsule in a sphere (its midpoint; half its length plus its radius): only pairs whose
    # spheres meet are measured; with groups on both sides, only inside groups whose spheres meet
    ma, ra = A.spheres()
    mb, rb = B.spheres()
    if A.groups is not None and B.groups is not None:
        ga, ca, sa = A.group_spheres()
        gb, cb, sb = B.group_spheres()
        d = ca[:, :, None, :] - cb[:, None, :, :]
        meet = np.einsum("tgkx,tgkx->tgk", d, d) < (sa[:, :, None] + sb[:, None, :] + m[:, None, None]) ** 2
        ia, ib = np.searchsorted(ga, A.groups), np.searchsorted(gb, B.groups)
        frame, i, j = np.nonzero(meet[:, ia][:, :, ib])
        d = ma[frame, i] - mb[frame, j]
        keep = np.einsum("pk,pk->p", d, d) < (ra[frame, i] + rb[frame, j] + m[frame]) ** 2
        frame, i, j = frame[keep], i[keep], j[keep]
    elif A.groups is not None:  # a grouped set against a few plain capsules (a hand and the body)
        ga, ca, sa = A.group_spheres()
        c = np.broadcast_to(ca[:, :, None, :], ca.shape[:2] + (B.count, 3))
        _, _, _, q = closest_points(c, c, B.a[:, None], B.b[:, None])
        meet = np.linalg.norm(q - c, axis=-1) < sa[:, :, None] + B.radius + m[:, None, None]
        frame, i, j = np.nonzero(meet[:, np.searchsorted(ga, A.groups)])
    else:
        d = ma[:, :, None, :] - mb[:, None, :, :]
        reach = ra[:, :, None] + rb[:, None, :] + m[:, None, None]
        frame, i, j = np.nonzero(np.einsum("tnmk,tnmk->tnm", d, d) < reach * reach)
    return _measure(A, B, T, frame, i, j, ma.mean(axis=1) - mb.mean(axis=1))


def _measure(A: Capsules, B: Capsules, T: int, frame, i, j, apart: np.ndarray) -> Contact:
    _, _, cp, cq = closest_points(A.a[frame, i], A.b[frame, i], B.a[frame, j], B.b[frame, j])
    gap = cp - cq
    dist = np.linalg.norm(gap, axis=-1)
    depth = A.radius[i] + B.radius[j] - dist
    fb = apart[frame]
    fb = np.where(np.linalg.norm(fb, axis=-1, keepdims=True) > 1e-9, fb, [0.0, 1.0, 0.0])
    normal = np.where((dist > 1e-9)[:, None], gap, fb)
    normal = normal / np.maximum(np.linalg.norm(normal, axis=-1, keepdims=True), 1e-12)
    return Contact(T, frame, i, j, depth, normal)


def separation(A: Capsules, B: Capsules, iterations: int = 6, tolerance: float = 1e-4,
               within: np.ndarray | None = None, way: str = "deepest", stride: int = 1,
               allowance: np.ndarray | None = None) -> np.ndarray:
    """A translation (T, 3) per frame moving the set A out of the set B. `way="deepest"`: along the
    deepest pair's own way out, or, where that does not clear within twice the depth (sets folded
    into each other), straight away from B's centre if that is shorter; `way="away"`: straight away
    from B's centre (two hands parting). The distance along a direction comes from
    Newton steps on the overlapping pairs (`_clearing_distance`), until nothing overlaps by more
    than `tolerance`. `within` (T, 3), optional: both directions lose their component along these unit
    normals (e.g. two hands parted sideways or up and down, not into the body); shorter vectors
    remove that much less of it (n . n of the component), zero ones nothing. `stride` > 1: frames
    are taken to follow on from each other; only every stride-th overlapping frame of a run is
    solved, the others take their nearest solved neighbour's move scaled by their own depth (an
    estimate: look again after moving). `allowance` (T,), optional: the overlap each frame may keep
    (e.g. what a recording already has there); A moves only as far as brings it back to that."""
    T = A.a.shape[0]
    depth, normal = contacts(A, B).deepest()
    out = np.zeros((T, 3))
    allow = None if allowance is None else np.broadcast_to(np.asarray(allowance, float), (T,))
    excess = depth if allow is None else depth - allow
    live = np.flatnonzero(excess > tolerance)
    if not len(live):
        return out
    if stride > 1:  # every stride-th frame of each run of overlapping frames (and the run's ends)
        run_start = np.r_[True, np.diff(live) != 1]
        pos = np.arange(len(live)) - np.maximum.accumulate(np.where(run_start, np.arange(len(live)), 0))
        run_end = np.r_[run_start[1:], True]
        picked = np.flatnonzero((pos % stride == 0) | run_end)
        solved = separation(A.select(live[picked]), B.select(live[picked]), iterations, tolerance,
                            None if within is None else np.asarray(within)[live[picked]], way,
                            allowance=None if allow is None else allow[live[picked]])
        # each other frame takes its nearest solved neighbour's way out, scaled to its own depth
        near_k = np.clip(np.searchsorted(picked, np.arange(len(live))), 0, len(picked) - 1)
        prev_k = np.clip(near_k - 1, 0, len(picked) - 1)
        nearer = np.where(np.abs(picked[prev_k] - np.arange(len(live))) < np.abs(picked[near_k]
                                                                                 - np.arange(len(live))),
                          prev_k, near_k)
        ratio = excess[live] / np.maximum(excess[live[picked]][nearer], tolerance)
        out[live] = solved[nearer] * np.clip(ratio, 0.0, 2.0)[:, None]
        return out
    # held poses repeat (nearly) the same frame: solve each distinct one once (to a millimetre; the
    # caller's next look takes what that leaves); frames are told apart by a hash of their capsules
    grid = np.round(np.concatenate([A.a[live], A.b[live], B.a[live], B.b[live]], axis=1) * 1e3)
    weights = np.random.default_rng(0).integers(1, 2**31, size=grid.shape[1:]).astype(np.int64)
    key = np.einsum("tnk,nk->t", grid.astype(np.int64), weights)
    if allow is not None:  # frames alike but for what they may keep are told apart too
        key = key + np.round(allow[live] * 1e3).astype(np.int64) * 1_000_003
    _, first, back = np.unique(key, return_index=True, return_inverse=True)
    back = back.ravel()
    live, repeat = live[first], live
    a, b = A.select(live), B.select(live)
    kept = None if allow is None else allow[live]
    ca, _ = bounding_spheres(a)
    cb, _ = bounding_spheres(b)
    away, first_way = ca - cb, normal[live]
    if within is not None:
        n = np.asarray(within, float)[live]
        away = away - np.sum(away * n, -1, keepdims=True) * n
        first_way = first_way - np.sum(first_way * n, -1, keepdims=True) * n
        first_way = np.where(np.linalg.norm(first_way, axis=-1, keepdims=True) > 0.2, first_way, away)
    away = np.where(np.linalg.norm(away, axis=-1, keepdims=True) > 1e-9, away, first_way)
    away /= np.maximum(np.linalg.norm(away, axis=-1, keepdims=True), 1e-12)
    first_way = first_way / np.maximum(np.linalg.norm(first_way, axis=-1, keepdims=True), 1e-12)
    # one enumeration of the pairs a move of up to a few depths can bring into contact
    pairs = _Pairs(a, b, contacts(a, b, margin=1.5 * depth[live] + 0.003))
    if way == "away":
        t = _clearing_distance(pairs, away, iterations, tolerance, allowance=kept)
        out[repeat] = (away * np.where(np.isfinite(t), t, 0.0)[:, None])[back]
        return out
    t = _clearing_distance(pairs, first_way, min(iterations, 3), tolerance, allowance=kept)
    move = first_way * np.where(np.isfinite(t), t, 0.0)[:, None]
    # where the deepest pair's way did not clear quickly (hands folded into each other), try
    # straight away from the other set and keep the shorter
    hard = np.flatnonzero(~np.isfinite(t) | (t > 2.0 * depth[live] + 1e-3))
    if len(hard):
        t2 = _clearing_distance(pairs, away, iterations, tolerance, hard, allowance=kept)
        better = t2[hard] < t[hard]
        move[hard[better]] = away[hard[better]] * t2[hard[better], None]
    out[repeat] = move[back]
    return out


def _clearing_distance(pairs: _Pairs, u: np.ndarray, iterations: int, tolerance: float,
                       todo: np.ndarray | None = None, allowance: np.ndarray | None = None) -> np.ndarray:
    """How far (n,) to move each frame's set along u (n, 3) until it clears the other, or overlaps it
    by no more than `allowance` (n,) (inf where it
    does not get there in `iterations` steps), measured on the enumerated `pairs`. Each step is
    Newton's on every overlapping pair, the deepest need winning: a pair's distance is convex in t,
    so a step clears it; pairs it newly brings into contact take the next step. A step along a
    direction that opens a pair slowly overshoots: the bracket between the last overlapping and the
    first clear t is then halved twice (contact, not a gap). Only the frames `todo` (default
    all) that still overlap are evaluated again."""
    n = len(u)
    t, lo = np.zeros(n), np.zeros(n)
    todo = np.arange(n) if todo is None else np.asarray(todo)
    asked = todo
    for _ in range(iterations):
        need = pairs.need(u, t, todo, tolerance, allowance)
        going = todo[need[todo] > 0]
        lo[going] = t[going]
        t[going] += need[going]
        todo = going
        if not len(todo):
            break
    t[todo] = np.inf
    ok = asked[np.isfinite(t[asked]) & (t[asked] > lo[asked] + 1e-4)]
    for _ in range(2):
        if not len(ok):
            break
        mid = t.copy()
        mid[ok] = 0.5 * (lo[ok] + t[ok])
        clear = pairs.need(u, mid, ok, tolerance, allowance)[ok] <= 0
        t[ok] = np.where(clear, mid[ok], t[ok])
        lo[ok] = np.where(clear, lo[ok], mid[ok])
    return t


def bounding_spheres(C: Capsules) -> tuple[np.ndarray, np.ndarray]:
    """Centre (T, 3) and radius (T,) of a sphere around every capsule of each frame."""
    ends = np.concatenate([C.a, C.b], axis=-2)
    r = np.concatenate([C.radius, C.radius])
    centre = ends.mean(axis=-2)
    radius = (np.linalg.norm(ends - centre[..., None, :], axis=-1) + r).max(axis=-1)
    return centre, radius


def near(A: Capsules, B: Capsules, margin: float = 0.0) -> np.ndarray:
    """(T,) bool: some capsule of B within `margin` of A's bounding sphere."""
    centre, radius = bounding_spheres(A)
    return np.any(point_gaps(centre, B) - radius[..., None] < margin, axis=-1)


def point_gaps(p: np.ndarray, C: Capsules) -> np.ndarray:
    """(T, n): how far the points p (T, 3) are outside each capsule of C (negative: inside)."""
    d = C.b - C.a
    rel = p[..., None, :] - C.a
    u = np.clip(_dot(rel, d) / np.maximum(_dot(d, d), _EPS), 0.0, 1.0)
    return np.linalg.norm(rel - u[..., None] * d, axis=-1) - C.radius
