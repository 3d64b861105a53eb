"""Transitions: filling the gap between two rows smoothly, velocity-continuous at both ends.

Each side of the gap is carried on from its clip's end with that end's own angular velocity w, along
`A(t) = qA exp(w f(t))` with `f(t) = t exp(-(t/tau)^2 / 2)`: f' = 1 and f'' = 0 at t = 0, and f dies
out after a few tau, so a fast end decelerates smoothly instead of running away (and never swings
further than 0.61 w tau). An arm joint (clavicle, upper arm, forearm) swings at most MAX_SWING (or
0.61 |w| MIN_CARRY, faster than 9.8 rad/s): where 0.61 |w| tau would be more, its tau is shortened
(to no less than MIN_CARRY), as a person stops the arm rather than swinging it on; recorded letters
that end at 3-4 m/s would otherwise swing the arm back through a straight elbow between two letters
(docs/realization.md, "Transitions"). The next clip is carried back from its start the same way. The
gap is the slerp from A(t) to B(t) by the minimum-jerk weight `w(u) = 10u^3 - 15u^4 + 6u^5` (w' =
w'' = 0 at both ends): at each end the motion is exactly the clip's pose and velocity, with no step
in acceleration either. Upstream instead eases every Euler channel to zero velocity at both ends:
the "disruption of flow" of the paper's study. The clips' end accelerations are not carried: the
recorded clips oscillate frame to frame, and extrapolating their accelerations overshoots. Root
translation and face weights follow the same scheme, linearly. A gap too short for the pose change
widens its window into the neighbouring clips (`blend_windows`), cross-fading from the recorded
frames there (docs/realization.md, "Transitions").
"""

from __future__ import annotations

import numpy as np

from ..quat import CHUNK, quat_exp, quat_mul, rotvec_between, slerp
from .pieces import PieceCache, digest

TAU_FRACTION = 0.4  # an end's velocity carries over this fraction of the gap ...
MAX_TAU = 0.15  # s ... and at most this long
MAX_ACCEL = 300.0  # rad/s^2: the peak joint acceleration a gap's blend may ask for ...
TARGET_ACCEL = 50.0  # rad/s^2: ... else its window widens until the blend peaks at this
EDGE_FRACTION = 0.3  # a widened window takes at most this fraction of each neighbouring clip ...
MAX_EDGE = 0.15  # s: ... and at most this long
MIN_JERK_PEAK_ACCEL = 10 / np.sqrt(3)  # peak of w'' for w(u) = 10u^3 - 15u^4 + 6u^5
MAX_SWING = 0.12  # rad: the furthest an arm joint is carried on past its clip's end (peak of w f(t)) ...
MIN_CARRY = 0.02  # s: ... by shortening its tau, never below this (the stop spread over a frame or two)
CARRY_PEAK = np.exp(-0.5)  # max of f(t) / tau


def end_velocity(values: np.ndarray, fps: float, at_start: bool) -> np.ndarray:
    """Per-second body-frame angular velocity (J, 3) of rotations (n, J, 4) at one end."""
    if len(values) < 2:
        return np.zeros(values.shape[1:-1] + (3,))
    a, b = (values[0], values[1]) if at_start else (values[-2], values[-1])
    return rotvec_between(a, b) * fps


def linear_velocity(values: np.ndarray, fps: float, at_start: bool) -> np.ndarray:
    if len(values) < 2:
        return np.zeros(values.shape[1:])
    return (values[1] - values[0]) * fps if at_start else (values[-1] - values[-2]) * fps


def minimum_jerk(u: np.ndarray) -> np.ndarray:
    return u**3 * (10 - 15 * u + 6 * u * u)


def carry(t: np.ndarray, tau: float) -> np.ndarray:
    """f(t) = t exp(-(t/tau)^2 / 2): slope 1 and no curvature at 0, fading after a few tau."""
    return t * np.exp(-0.5 * (t / tau) ** 2)


def carry_tau(w: np.ndarray, tau, bounded: np.ndarray | None = None) -> np.ndarray:
    """Per joint, how long the angular velocities w (..., J, 3) are carried: tau, shortened where the
    carried swing (CARRY_PEAK |w| tau) would go further than MAX_SWING (to no less than MIN_CARRY),
    on the `bounded` joints (J,) bool (None: every joint)."""
    speed = np.linalg.norm(w, axis=-1)
    short = np.minimum(tau, np.maximum(MAX_SWING / np.maximum(CARRY_PEAK * speed, 1e-12), MIN_CARRY))
    return short if bounded is None else np.where(bounded, short, np.broadcast_to(tau, short.shape))


def _grid(frames: int, fps: float) -> tuple[np.ndarray, float, float]:
    h = (frames + 1) / fps
    return np.arange(1, frames + 1) / fps, h, min(TAU_FRACTION * h, MAX_TAU)


def fill_gap(before: np.ndarray, after: np.ndarray, frames: int, fps: float,
             bounded: np.ndarray | None = None) -> np.ndarray:
    """Rotations (frames, J, 4) strictly between the clip `before` (n, J, 4), ending at frame e, and
    the clip `after`, starting at frame e + frames + 1. (One gap, readable; realisation uses the
    batched `fill_gaps`, which computes the same curves.)"""
    t, h, tau = _grid(frames, fps)
    out = np.empty((frames,) + before.shape[1:])
    out[:] = before[-1]
    wa, wb = end_velocity(before, fps, False), end_velocity(after, fps, True)
    # Only joints that move at either end or differ between the ends need a curve.
    live = np.flatnonzero(np.any(wa != 0, axis=-1) | np.any(wb != 0, axis=-1)
                          | np.any(before[-1] != after[0], axis=-1))
    if len(live):
        qa, qb, wa, wb = before[-1][live], after[0][live], wa[live], wb[live]
        cap = None if bounded is None else np.asarray(bounded)[live]
        ta, tb = carry_tau(wa, tau, cap), carry_tau(wb, tau, cap)
        a = quat_mul(qa[None], quat_exp(wa[None] * carry(t[:, None], ta[None])[..., None]))
        b = quat_mul(qb[None], quat_exp(-wb[None] * carry((h - t)[:, None], tb[None])[..., None]))
        out[:, live] = slerp(a, b, np.broadcast_to(minimum_jerk(t / h)[:, None], a.shape[:2]))
    return out


def fill_gap_linear(before: np.ndarray, after: np.ndarray, frames: int, fps: float) -> np.ndarray:
    """The same for vectors (root translation, face weights): (frames, ...) strictly inside the gap."""
    t, h, tau = _grid(frames, fps)
    shape = (frames,) + (1,) * (before.ndim - 1)
    va, vb = linear_velocity(before, fps, False), linear_velocity(after, fps, True)
    a = before[-1][None] + va[None] * carry(t, tau).reshape(shape)
    b = after[0][None] - vb[None] * carry(h - t, tau).reshape(shape)
    w = minimum_jerk(t / h).reshape(shape)
    return a * (1 - w) + b * w


def blend_windows(rot: np.ndarray, ends: np.ndarray, starts: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                  fps: float) -> tuple[np.ndarray, np.ndarray]:
    """Frames (lead, trail) by which each gap's blend reaches into the clip before it and the clip after
    it. A minimum-jerk move over an angle theta in H seconds peaks at 5.77 theta / H^2 rad/s^2. A gap
    (frame ends[g] to starts[g]) whose largest joint angle between the two poses would need more than
    MAX_ACCEL widens to the window that needs TARGET_ACCEL: half the missing frames from each clip,
    each side at most EDGE_FRACTION of its clip's frames (lo[g] / hi[g]: the clip's first / last frame;
    after the blend at the clip's other end) and MAX_EDGE seconds; what one side has no room for, the
    other takes. Long enough gaps get (0, 0): most of every recorded sign stays as recorded."""
    theta = np.linalg.norm(rotvec_between(rot[ends], rot[starts]), axis=-1).max(axis=-1)
    have = (starts - ends) / fps
    short = MIN_JERK_PEAK_ACCEL * theta > MAX_ACCEL * have**2
    need = np.where(short, np.sqrt(MIN_JERK_PEAK_ACCEL * theta / TARGET_ACCEL) * fps - (starts - ends), 0.0)
    need = np.ceil(np.maximum(need, 0.0)).astype(np.int64)
    cap = int(MAX_EDGE * fps)
    lo = np.maximum(lo, np.concatenate([[-1], starts[:-1]]))  # a row's frames before its own blend
    room_a = np.maximum(np.minimum(np.floor(EDGE_FRACTION * (ends - lo)).astype(np.int64), cap), 0)
    room_b = np.maximum(np.minimum(np.floor(EDGE_FRACTION * (hi - starts)).astype(np.int64), cap), 0)
    # half each side; what one clip has no room for, the other takes (within its own room)
    lead = np.minimum((need + 1) // 2, room_a)
    trail = np.minimum(need - lead, room_b)
    lead = np.minimum(need - trail, room_a)
    return np.maximum(lead, 0), np.maximum(trail, 0)


def fill_gaps(rot: np.ndarray, root: np.ndarray, face: np.ndarray, ends: np.ndarray, starts: np.ndarray,
              moving_before: np.ndarray, moving_after: np.ndarray, fps: float,
              lead: np.ndarray | None = None, trail: np.ndarray | None = None,
              bounded: np.ndarray | None = None, pieces: PieceCache | None = None) -> None:
    """Every gap of a timeline at once, in place: gap g lies strictly between frame ends[g] (the last
    frame of a row) and starts[g] (the first of the next). `moving_before[g]` says whether the row
    before has a frame ends[g] - 1 to take its end velocity from, `moving_after[g]` whether the row
    after has a frame starts[g] + 1. Without `lead`/`trail`, the same curves as `fill_gap`, batched
    over all gaps. With them (see `blend_windows`), gap g's blend runs from frame ends[g] - lead[g]
    to starts[g] + trail[g]: inside the clips the curves A and B are the recorded frames themselves
    (only carried on beyond the clip's end), so the window's edges keep the clips' pose, velocity and
    acceleration and the recorded motion fades out under the minimum-jerk weight. `pieces`
    (pieces.py): each gap's rotations kept under the digest of the frames it reads, its size and the
    joints animated; a gap found there is not computed again (the same numbers: every step below is
    per frame and joint, so a gap computed alone equals the gap computed in the batch)."""
    n = starts - ends - 1
    lead = np.zeros_like(n) if lead is None else np.asarray(lead, dtype=np.int64)
    trail = np.zeros_like(n) if trail is None else np.asarray(trail, dtype=np.int64)
    keep = n + lead + trail > 0
    ends, starts, n, lead, trail = ends[keep], starts[keep], n[keep], lead[keep], trail[keep]
    ma, mb = moving_before[keep], moving_after[keep]
    if not len(n):
        return
    m = n + lead + trail  # frames the blend rewrites
    gi = np.repeat(np.arange(len(m)), m)
    step = np.arange(len(gi)) - np.repeat(np.cumsum(m) - m, m) + 1 - lead[gi]  # frames after ends[g]
    frames = ends[gi] + step
    h = (n + 1) / fps  # the gap: how long each end's velocity is carried
    t = step / fps
    tau_g = np.minimum(TAU_FRACTION * h, MAX_TAU)
    tau = tau_g[gi]
    fa, fb = carry(np.maximum(t, 0.0), tau), carry(np.maximum(h[gi] - t, 0.0), tau)
    w = minimum_jerk((step + lead[gi]) / (m + 1)[gi])
    # A: the clip before up to its end, then carried on; B: carried back to the next clip's start.
    ia = np.minimum(frames, ends[gi])
    ib = np.maximum(frames, starts[gi])

    qa, qb = rot[ends], rot[starts]
    prev = rot[np.where(ma, ends - 1, ends)]
    nxt = rot[np.where(mb, starts + 1, starts)]
    wa = rotvec_between(prev, qa) * fps  # zero where there is no earlier frame
    wb = rotvec_between(qb, nxt) * fps
    widened = np.repeat(lead + trail > 0, m)
    live = np.flatnonzero(np.any(wa != 0, axis=(0, 2)) | np.any(wb != 0, axis=(0, 2))
                          | np.any(qa != qb, axis=(0, 2))
                          | np.any(rot[ia[widened]] != rot[ib[widened]], axis=(0, 2)))
    still = np.setdiff1d(np.arange(rot.shape[1]), live)
    keys, cached = _gap_pieces(pieces, rot, ends, starts, n, lead, trail, ma, mb, fps, live, bounded)
    known = np.array([c is not None for c in cached], bool) if keys else np.zeros(len(n), bool)
    todo = np.repeat(~known, m)  # the frames of the gaps not found in `pieces`
    if len(still):
        rot[frames[todo, None], still[None, :]] = qa[gi[todo]][:, still]
    block = max(1, CHUNK // max(len(live), 1))  # frames per block: the arrays stay in cache
    wa, wb = wa[:, live], wb[:, live]
    cap = None if bounded is None else np.asarray(bounded)[live]
    ta, tb = carry_tau(wa, tau_g[:, None], cap), carry_tau(wb, tau_g[:, None], cap)  # (gaps, live)
    ra, rb = np.maximum(t, 0.0)[:, None], np.maximum(h[gi] - t, 0.0)[:, None]
    sel = np.flatnonzero(todo)
    src_a, src_b = rot[ia[sel]][:, live], rot[ib[sel]][:, live]  # read before any frame is rewritten
    for s in range(0, len(sel) if len(live) else 0, block):
        e = sel[s : s + block]
        g, sl = gi[e], slice(s, s + block)
        a = quat_mul(src_a[sl], quat_exp(wa[g] * carry(ra[e], ta[g])[..., None]))
        b = quat_mul(src_b[sl], quat_exp(-wb[g] * carry(rb[e], tb[g])[..., None]))
        rot[frames[e, None], live[None, :]] = slerp(a, b, np.broadcast_to(w[e, None], a.shape[:2]))
    for g, key in enumerate(keys):  # a gap's frames: from its blend's first to its last
        window = slice(ends[g] - lead[g] + 1, starts[g] + trail[g])
        if cached[g] is None:
            pieces.put(key, (rot[window].copy(),))
        else:
            rot[window] = cached[g][0]

    for values, clip01 in ((root, False), (face, True)):
        va, vb = values[ends], values[starts]
        da = (va - values[np.where(ma, ends - 1, ends)]) * fps
        db = (values[np.where(mb, starts + 1, starts)] - vb) * fps
        a = values[ia] + da[gi] * fa[:, None]
        b = values[ib] - db[gi] * fb[:, None]
        out = a * (1 - w[:, None]) + b * w[:, None]
        values[frames] = np.clip(out, 0.0, 1.0) if clip01 else out


def _gap_pieces(pieces: PieceCache | None, rot: np.ndarray, ends, starts, n, lead, trail, ma, mb,
                fps: float, live: np.ndarray, bounded) -> tuple[list[tuple], list]:
    """Per gap, its key in `pieces` and what is kept there under it (None: not there); ([], [])
    without `pieces`. A gap reads the frames from its blend's start (or the frame before the clip's
    end, for its velocity) to the clip's end, and the same after it."""
    if pieces is None:
        return [], []
    common = (fps, live.tobytes(), None if bounded is None else np.asarray(bounded)[live].tobytes())
    keys, values = [], []
    for g in range(len(n)):
        e, s = int(ends[g]), int(starts[g])
        a0 = min(e - int(lead[g]) + 1, e - int(ma[g]))
        b1 = max(s + int(trail[g]) - 1, s + int(mb[g]))
        key = ("gap", int(n[g]), int(lead[g]), int(trail[g]), bool(ma[g]), bool(mb[g]), common,
               digest(rot[a0 : e + 1]), digest(rot[s : b1 + 1]))
        keys.append(key)
        values.append(pieces.get(key))
    return keys, values
