"""Elbows kept human in the frames realisation makes up (transitions, lead-in and lead-out).

A transition carries each joint's end velocity on from a clip (transitions.py); after a fast row the
forearm can swing on through the straight arm into a bend no elbow has, or out of the plane its hinge
allows. `limit_elbows` brings such frames back, per arm, vectorised over the frames:
- the hinge axis is the upper arm's own (in its local frame), measured on the frames the clips play:
  the mean bend axis, weighted by how bent the arm is;
- the forearm's direction is split into its flexion about that hinge (angle from the upper arm) and
  its angle out of the hinge plane; the flexion is kept within [FLEX_MIN, FLEX_MAX] and the angle
  out of the plane within OFF_PLANE, each by a soft knee (identity up to SOFT before the bound, then
  a C1 curve towards it); a run's bounds widen to what the kept frames on either side of it do, so
  its ends keep their pose and velocity;
- the forearm then turns by the minimal swing onto the corrected direction (its twist kept); the hand
  and fingers keep their local rotations.
`keep_elbows_in_front` turns an elbow that a transition carries behind the back plane back in front
of it (about the shoulder-wrist axis, by the arm solver of arm.py), over the whole run, faded in from
the kept frames at its ends. `keep_wrists` keeps the wrist's
roll and bend within range. Frames the recordings play are never touched; inflected rows are already
hinged and kept in front by the IK (arm.py).
"""

from __future__ import annotations

import numpy as np

from ..ik import signed_angle, swing_q
from ..quat import quat_exp, quat_inv, quat_mul, quat_rotate, slerp
from .pose import Pose
from .rig import SIDES, Rig

FLEX_MIN = np.radians(0.0)  # no hyperextension
FLEX_MAX = np.radians(155.0)
OFF_PLANE = np.radians(12.0)  # the carrying angle and some slack
SOFT = np.radians(4.0)  # width of the soft edge
HINGE_SAMPLES = 200  # played frames the hinge axis is measured on
ELBOW_SOFT = 0.02  # m: elbows this near the back plane are looked at (the IK's soft limit begins here)
ELBOW_EASE = 0.1  # s: next to a kept frame an elbow may be as deep as that frame's, fading over this


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-12)


def _knee_floor(x: np.ndarray, lo: np.ndarray, s: float) -> np.ndarray:
    """x where x >= lo + s; below, lo + s exp((x - lo - s) / s): C1 at the knee, never below lo."""
    knee = lo + s
    return np.where(x >= knee, x, lo + s * np.exp(np.minimum(x - knee, 0.0) / s))


def _knee_ceiling(x: np.ndarray, hi: np.ndarray, s: float) -> np.ndarray:
    return -_knee_floor(-x, -hi, s)


def hinge_axis(pose: Pose, rig: Rig, side: str) -> np.ndarray | None:
    """The elbow's hinge axis (3,) in the upper arm's frame, from the pose's bent frames (None if the
    arm is never bent by more than 20 degrees)."""
    arm = rig.arm(side)
    up, lo, hand = arm["UpperArm"], arm["LowerArm"], arm["Hand"]
    s, e, w = pose.position(up), pose.position(lo), pose.position(hand)
    n = np.cross(_unit(e - s), _unit(w - e))
    weight = np.linalg.norm(n, axis=-1)
    if not np.any(weight > np.sin(np.radians(20.0))):
        return None
    local = quat_rotate(quat_inv(pose.world_quat(up)), n)  # |n| = sin(flexion): bent frames weigh more
    return _unit(local.sum(axis=0))


def hinges(rot: np.ndarray, root: np.ndarray, rig: Rig, played: np.ndarray) -> dict[str, np.ndarray | None]:
    """Each arm's hinge axis (`hinge_axis`), measured on a sample of the `played` frames."""
    played = played[:: max(1, len(played) // HINGE_SAMPLES)]  # the hinge is one axis: a sample does
    reference = Pose(rig.skeleton, rot[played], root[played], copy=False)
    return {side: hinge_axis(reference, rig, side) if rig.arm_ready(side) else None for side in SIDES}


def limit_elbows(rot: np.ndarray, root: np.ndarray, rig: Rig, frames: np.ndarray, played: np.ndarray,
                 axes: dict[str, np.ndarray | None] | None = None, world: dict | None = None) -> int:
    """Correct the elbows of `frames` (indices into the timeline rot (T, J, 4), root (T, 3)) in place,
    with each arm's hinge measured on the `played` frames (or given: `axes`, from `hinges`). Returns
    how many frames changed. `world`: the arms' `arm_world` of the frames and of the kept frames
    around their runs, if already at hand (`elbow_changes`)."""
    return int(elbow_changes(rot, root, rig, frames, played, axes, world).sum())


def elbow_changes(rot: np.ndarray, root: np.ndarray, rig: Rig, frames: np.ndarray, played: np.ndarray,
                  axes: dict[str, np.ndarray | None] | None = None, world: dict | None = None) -> np.ndarray:
    """`limit_elbows`, returning which of the (filtered) frames changed. `world`: per ready side,
    (`arm_world` of the frames, `arm_world` of the kept frames before each run then after each)."""
    frames = np.asarray(frames, dtype=np.int64)
    frames = frames[(frames > 0) & (frames < len(rot) - 1)]  # every run lies between two kept frames
    changed = np.zeros(len(frames), bool)
    if not len(frames) or not len(played):
        return changed
    sk = rig.skeleton
    axes = hinges(rot, root, rig, played) if axes is None else axes
    lo_run, hi_run = _runs(frames)
    run = np.repeat(np.arange(len(lo_run)), hi_run - lo_run + 1)
    if world is None:
        ends = np.concatenate([frames[lo_run] - 1, frames[hi_run] + 1])  # the kept frames around each run
        pose = Pose(sk, rot[frames], root[frames], copy=False)
        kept = Pose(sk, rot[ends], root[ends], copy=False)
        world = {side: (arm_world(pose, rig, side), arm_world(kept, rig, side))
                 for side in SIDES if axes.get(side) is not None}
    for side in SIDES:
        hinge = axes[side]
        if hinge is None:
            continue
        u_p, h, low, lq, uq, flex, off = _elbow(world[side][0], hinge)
        *_, e_flex, e_off = _elbow(world[side][1], hinge)
        # a run's bounds widen to what the frames around it do, so the run's ends stay as they are
        n = len(lo_run)
        flex_lo = np.minimum(FLEX_MIN, np.minimum(e_flex[:n], e_flex[n:]) - SOFT)[run]
        flex_hi = np.maximum(FLEX_MAX, np.maximum(e_flex[:n], e_flex[n:]) + SOFT)[run]
        off_cap = np.maximum(OFF_PLANE, np.maximum(np.abs(e_off[:n]), np.abs(e_off[n:])) + SOFT)[run]
        flex2 = _knee_ceiling(_knee_floor(flex, flex_lo, SOFT), flex_hi, SOFT)
        off2 = np.sign(off) * _knee_ceiling(np.abs(off), off_cap, SOFT)
        fix = (np.abs(flex2 - flex) > 1e-6) | (np.abs(off2 - off) > 1e-6)
        if not fix.any():
            continue
        k = np.flatnonzero(fix)
        c, s_ = np.cos(flex2[k])[:, None], np.sin(flex2[k])[:, None]
        plane_dir = c * u_p[k] + s_ * np.cross(h[k], u_p[k])
        wanted = np.cos(off2[k])[:, None] * plane_dir + np.sin(off2[k])[:, None] * h[k]
        new_world = quat_mul(swing_q(low[k], wanted), lq[k])
        rot[frames[k], rig.arm(side)["LowerArm"]] = quat_mul(quat_inv(uq[k]), new_world)
        changed[k] = True
    return changed


def arm_world(pose: Pose, rig: Rig, side: str) -> tuple[np.ndarray, ...]:
    """Per frame: the upper arm's and the forearm's world rotations, the upper arm's direction and the
    forearm's (what `limit_elbows` measures, before the hinge comes in)."""
    sk = rig.skeleton
    arm = rig.arm(side)
    up, lo = arm["UpperArm"], arm["LowerArm"]
    uq, lq = pose.world_quat(up), pose.world_quat(lo)
    u = _unit(quat_rotate(uq, np.broadcast_to(sk.offsets[lo], uq.shape[:-1] + (3,))))
    low = _unit(quat_rotate(lq, np.broadcast_to(sk.offsets[arm["Hand"]], lq.shape[:-1] + (3,))))
    return uq, lq, u, low


def _elbow(world: tuple[np.ndarray, ...], hinge: np.ndarray):
    """Per frame of `arm_world`: the upper arm across the hinge, the hinge, the forearm direction, the
    two world rotations, the flexion about the hinge and the forearm's angle out of the hinge plane."""
    uq, lq, u, low = world
    h = _unit(quat_rotate(uq, np.broadcast_to(hinge, uq.shape[:-1] + (3,))))
    u_p = _unit(u - np.sum(u * h, -1, keepdims=True) * h)
    off = np.arcsin(np.clip(np.sum(low * h, -1), -1.0, 1.0))
    flex = signed_angle(u_p, _unit(low - np.sum(low * h, -1, keepdims=True) * h), h)
    return u_p, h, low, lq, uq, flex, off


def _runs(frames: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start and end (inclusive) of each run of consecutive frame indices."""
    cut = np.flatnonzero(np.diff(frames) != 1)
    return np.concatenate([[0], cut + 1]), np.concatenate([cut, [len(frames) - 1]])


def keep_wrists(rot: np.ndarray, rig: Rig, frames: np.ndarray) -> int:
    """Wrists kept within their range in the runs of made-up `frames` (indices into rot (T, J, 4),
    in place), each run between two frames the clips play (or the rest pose). Returns the runs
    changed. Two things a transition's slerp of the hand can do that a wrist cannot:
    - roll: between two rolls about the forearm nearly half a turn apart, the short way can pass the
      wrist through a roll beyond WRIST_TWIST; the run's roll then takes the other way round (turned
      back by a full turn, eased in by the minimum-jerk weight over the run, so both ends keep their
      pose and velocity);
    - bend: carried on past its end, a bend can grow beyond WRIST_BEND; it is capped softly at
      the larger of WRIST_BEND and the bends at the run's two ends (identity up to SOFT below);
    - a roll that a fast clip end carries on past WRIST_TWIST either way round is capped softly
      the same way (at the larger of WRIST_TWIST and the rolls at the run's ends)."""
    from .guard import WRIST_BEND, WRIST_TWIST, swing_twist_q

    frames = np.asarray(frames, dtype=np.int64)
    frames = frames[(frames > 0) & (frames < len(rot) - 1)]
    if not len(frames):
        return 0
    sk = rig.skeleton
    lo, hi = _runs(frames)
    changed = 0
    for side in SIDES:
        hand = rig.arm(side)["Hand"]
        if hand is None:
            continue
        axis = _unit(sk.offsets[hand])
        # cheap test first, over every made-up frame at once: which runs come near a limit at all
        q = rot[frames, hand]
        swing_all, tw_all = swing_twist_q(q, axis)
        # a roll the short way past half a turn shows as a wrapped roll beyond the limit somewhere
        near_limit = 2 * np.arctan2(np.abs(tw_all[:, :3] @ axis), np.abs(tw_all[:, 3])) > WRIST_TWIST
        near_limit |= 2 * np.arccos(np.clip(np.abs(swing_all[:, 3]), 0.0, 1.0)) > WRIST_BEND - SOFT
        suspect = np.flatnonzero(np.maximum.reduceat(near_limit, lo))
        for a, b in zip(lo[suspect], hi[suspect], strict=True):
            span = np.arange(frames[a] - 1, frames[b] + 2)
            swing, tw = swing_twist_q(rot[span, hand], axis)
            roll = np.unwrap(2 * np.arctan2(tw[:, :3] @ axis, tw[:, 3]))
            bend_vec = _rotvec(swing)
            bend = np.linalg.norm(bend_vec, axis=-1)
            cap = max(WRIST_BEND, bend[0], bend[-1])
            over_roll = np.abs(roll).max() > WRIST_TWIST
            over_bend = bend.max() > cap - SOFT
            if not (over_roll or over_bend):
                continue
            if over_roll:
                other = roll - 2 * np.pi * np.sign(roll[-1] - roll[0]) * _ease(len(span))
                if np.abs(other).max() < np.abs(roll).max():
                    roll = other
                # a roll carried on past the range either way is capped softly, as the bend is
                roll_cap = max(WRIST_TWIST, abs(roll[0]), abs(roll[-1]))
                size = np.abs(roll)
                roll_knee = roll_cap - SOFT
                capped = roll_knee + SOFT * -np.expm1(-(size - roll_knee) / SOFT)
                roll = np.sign(roll) * np.where(size > roll_knee, capped, size)
            knee = cap - SOFT
            bend2 = np.where(bend > knee, knee + SOFT * -np.expm1(-(bend - knee) / SOFT), bend)
            bend_vec = bend_vec * (bend2 / np.maximum(bend, 1e-12))[:, None]
            half = 0.5 * roll
            twist = np.concatenate([axis * np.sin(half)[:, None], np.cos(half)[:, None]], axis=-1)
            inner = slice(1, -1)
            rot[span[inner], hand] = quat_mul(quat_exp(bend_vec[inner]), twist[inner])
            changed += 1
    return changed


def _rotvec(q: np.ndarray) -> np.ndarray:
    q = np.where(q[..., 3:4] < 0, -q, q)
    angle = 2 * np.arctan2(np.linalg.norm(q[..., :3], axis=-1), q[..., 3])
    return _unit(q[..., :3]) * angle[..., None]


def _ease(n: int) -> np.ndarray:
    return _ease_at(np.linspace(0.0, 1.0, n))


def _ease_at(u: np.ndarray) -> np.ndarray:
    return u**3 * (10 - 15 * u + 6 * u * u)


def elbow_scan(rot: np.ndarray, root: np.ndarray, rig: Rig, frames: np.ndarray):
    """What `keep_elbows_in_front` looks at, per frame of the runs of `frames` (filtered as there):
    (frames, run starts, run ends, run of each frame, the pose of the frames, per ready side
    (the elbow's depth behind the back plane, the depth allowed, whether it comes near)); None where
    there is nothing to look at (no frames, no back plane)."""
    frames = np.asarray(frames, dtype=np.int64)
    frames = frames[(frames > 0) & (frames < len(rot) - 1)]
    if not len(frames):
        return None
    sk, body = rig.skeleton, rig.body
    lo_run, hi_run = _runs(frames)
    run = np.repeat(np.arange(len(lo_run)), hi_run - lo_run + 1)
    ends = np.concatenate([frames[lo_run] - 1, frames[hi_run] + 1])
    pose = Pose(sk, rot[frames], root[frames], copy=False)
    kept = Pose(sk, rot[ends], root[ends], copy=False)
    plane, kept_plane = body.back_plane(pose), body.back_plane(kept)
    if plane is None:
        return None
    n = len(lo_run)
    sides = {}
    for side in SIDES:
        if not rig.arm_ready(side):
            continue
        arm = rig.arm(side)
        depth = np.sum((pose.position(arm["LowerArm"]) - plane[0]) * plane[1], -1)
        wrist = np.sum((pose.position(arm["Hand"]) - plane[0]) * plane[1], -1)
        end_depth = np.sum((kept.position(arm["LowerArm"]) - kept_plane[0]) * kept_plane[1], -1)
        allowed = np.maximum(0.0, np.maximum(end_depth[:n], end_depth[n:]))[run]
        sides[side] = depth, allowed, (depth > allowed - ELBOW_SOFT) & (wrist < 0)
    return frames, lo_run, hi_run, run, pose, sides


def elbow_stretch(rot: np.ndarray, root: np.ndarray, rig: Rig, frames: np.ndarray,
                  scan=None) -> dict[str, np.ndarray]:
    """Per ready side, per run of `frames` (as `keep_elbows_in_front` takes them): the arm's largest
    stretch (arm.stretch) in the run if an elbow there comes near the back plane, else NaN. The
    solver's soft clamp for the runs it is given starts at `soft_start` of the largest of these.
    `scan`: `elbow_scan` of the frames, if at hand."""
    from .arm import stretch

    scan = elbow_scan(rot, root, rig, frames) if scan is None else scan
    if scan is None:
        return {}
    _, lo_run, _, run, pose, sides = scan
    out = {}
    for side, (_, _, near) in sides.items():
        worst = np.maximum.reduceat(stretch(pose, rig, side), lo_run)
        out[side] = np.where(np.maximum.reduceat(near, lo_run), worst, np.nan)
    return out


def keep_elbows_in_front(rot: np.ndarray, root: np.ndarray, rig: Rig, frames: np.ndarray,
                         fps: float = 60.0, softs: dict[str, float] | None = None, scan=None) -> int:
    """Elbows of the made-up `frames` (runs between kept frames; rot (T, J, 4) edited in place) turned
    about the shoulder-wrist axis, the wrist and hand staying where they are, where they would pass
    behind the back plane (body.py) while the wrist is in front of it: a transition between two rows
    slerps the joints, not the elbow's place. Each run may go as deep as its two end frames do (the
    recordings' own depth). The solver is given every frame of a run that comes near the plane (it
    eases the swivel along what it is given), its result is faded in from each kept frame over
    ELBOW_EASE (so the run's ends keep their pose: a turn right up to a recorded frame steps at it),
    and a run whose turned elbow would end up deeper beyond its allowance than before (the wrist
    itself near the plane, where no swivel helps) keeps its own. `softs`: per side where the
    solver's soft clamp starts (`elbow_stretch`), when only some runs are given; `scan`: `elbow_scan`
    of the frames, if at hand. Returns the frames changed."""
    from .arm import reach

    scan = elbow_scan(rot, root, rig, frames) if scan is None else scan
    if scan is None:
        return 0
    frames, lo_run, hi_run, run, pose, sides = scan
    sk, body = rig.skeleton, rig.body
    changed = np.zeros(len(frames), bool)
    n = len(lo_run)
    step = np.arange(len(frames)) - lo_run[run] + 1  # frames from the kept frame before the run
    back = hi_run[run] - np.arange(len(frames)) + 1  # ... and to the kept frame after it
    fade = _ease_at(np.minimum(np.minimum(step, back) / (ELBOW_EASE * fps), 1.0))
    for side, (depth, allowed, near) in sides.items():
        arm = rig.arm(side)
        if not near.any():
            continue
        # the whole run of a frame that comes near: the solver eases the swivel along what it is
        # given, and a correction cut off inside a run would step at the cut
        bad = np.flatnonzero(np.isin(run, run[near]))
        sub = Pose(sk, rot[frames[bad]], root[frames[bad]])
        segments = np.cumsum(np.r_[True, np.diff(frames[bad]) != 1])
        reach(sub, rig, side, sub.position(arm["Hand"]), segments=segments, keep_swivel=True,
              elbow_allowance=allowed[bad], soft=None if softs is None else softs[side])
        # where the wrist itself is near the plane no swivel keeps the elbow in front; a turn that
        # leaves a run's elbow deeper beyond its allowance than the transition had it is no correction
        # (decided per run: a run taken in part would step where it is cut)
        new_plane = body.back_plane(sub)
        new_depth = np.sum((sub.position(arm["LowerArm"]) - new_plane[0]) * new_plane[1], -1)
        runs = run[bad]
        worst_old = np.full(n, -np.inf)
        worst_new = np.full(n, -np.inf)
        np.maximum.at(worst_old, runs, depth[bad] - allowed[bad])
        np.maximum.at(worst_new, runs, new_depth - allowed[bad])
        take = (worst_new <= np.maximum(worst_old, 0.0) + 1e-9)[runs]
        # faded in from each kept frame over ELBOW_EASE: the solver eases the swivel along the run
        # up to its ends, and a turn right up to a kept frame would step at it
        k = bad[take]
        rot[frames[k]] = slerp(rot[frames[k]], sub.rotations[take], fade[k, None])
        changed[bad[take]] = True
    return int(changed.sum())
