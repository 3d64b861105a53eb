"""Hands that touch but never pass through each other, the torso, the neck or the head.

`keep_hands_apart(rot, root, rig, fps, recorded) -> list[Adjustment]` runs on a whole timeline
(local rotations (T, J, 4), root (T, 3)), in place, after the transitions are filled:
1. Each hand is a set of capsules (palm and finger segments, body.py); the body is the torso, neck
   and head capsules. Only edited frames where a sphere around a hand (from its wrist) comes near the
   other hand or the body are looked at. There the overlap is measured and a way out found
   (converter.collision.separation): the two hands part straight away from each other by half of
   it each, sideways or up and down (in the torso's frontal plane, so that parting never pushes a
   hand into the body); a hand inside the body moves out the shortest way (across a straight arm,
   which cannot lengthen). Contact is allowed (depth 0), penetration is not.
2. The pushes are spread over time so that the hands ease apart and back (never pop): per hand the
   push's size is the upper envelope of bumps of half-width SPREAD seconds (narrower where a recorded
   frame is nearer) around every frame that needs one (at least what each frame needs), its
   direction the bump-weighted mean of the pushes.
3. Each moved hand is reached by the arm solver (arm.py): the wrist to its pushed position, the hand
   keeping its world orientation (unless that would bend the wrist beyond its range, guard.py), the
   elbow its swivel; fingers unchanged, so the capsules move as the wrist does. What a pass leaves
   (e.g. a pushed hand meeting the other) the next one takes, up to PASSES.
Recorded motion is not touched (converter/realize/recorded.py): only the frames our edits wrote
(inflections, arm overrides, holds, non-manual turns, transitions, the lead-in and lead-out) may move,
and only as far as their overlap exceeds the recording's own at that frame (a made-up frame may keep
the recorded overlaps on either side of its gap, blended across it); the pushes ease out inside
those frames, never into a recorded one. A row without inflection is exactly its recording. The
frames it moved are reported as `Adjustment`s (side, reason, the run of frames, how far the wrist
moved, the frames that needed it).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

from ..collision import contacts, point_gaps, separation
from .arm import arm_lengths, reach
from .guard import clamp_wrist
from .pieces import PieceCache, digest
from .pose import Pose
from .recorded import OWN, Recorded
from .rig import SIDES, Rig

SPREAD = 0.2  # s: pushes ease in and out over this long around the frames that need them
TOLERANCE = 0.001  # m: overlaps this small are contact
PASSES = 5
SMOOTH = 2  # frames: sigma of the Gaussian that rounds the pushes' envelope
STRIDE = 3  # frames: the way out is solved on every third frame of a contact, the rest estimated


@dataclass(frozen=True)
class Adjustment:
    """A run of frames first..last in which a guard moved one hand's wrist (by up to `shift` m;
    `moved` (last - first + 1,) per frame), because in the frames `needed` (timeline indices) the
    hand overlapped the other hand ("hand-hand") or the body ("hand-body")."""

    side: str  # "dom" or "ndom" (before any mirroring)
    reason: str
    first: int
    last: int
    shift: float
    moved: np.ndarray = field(repr=False, compare=False, default_factory=lambda: np.zeros(0))
    needed: np.ndarray = field(repr=False, compare=False, default_factory=lambda: np.zeros(0, int))

    def to_dict(self) -> dict:
        return {"side": self.side, "reason": self.reason, "first": self.first, "last": self.last,
                "shift": round(self.shift, 5), "needed": len(self.needed)}


def _bump(width: int) -> np.ndarray:
    """1 at 0 falling to 0 at +-width (minimum-jerk shaped), length 2 width + 1."""
    u = np.abs(np.arange(-width, width + 1)) / (width + 1)
    return 1 - u**3 * (10 - 15 * u + 6 * u * u)


def spread(push: np.ndarray, width: int, room: np.ndarray | None = None) -> np.ndarray:
    """Pushes (T, 3) eased over time (module docstring, step 2): the size is the envelope
    max_k |push(k)| bump_k(t - k) >= |push(t)|, the direction the bump-weighted sum of the pushes
    (where that turns away from a frame's own push, the next pass adds what is missing). `room`
    (T,) frames, optional: a push at frame k eases over at most room[k] frames on either side (its
    bump narrows), so that it never reaches the frames a guard must not move."""
    if width < 1 or not np.any(push):
        return push.copy()
    # a frame's result depends on the pushes within width + 3 SMOOTH of it: each run of frames that
    # near a push is eased on its own (the same numbers, without sweeping the whole timeline)
    reach = width + 3 * SMOOTH + 1
    pushed = np.flatnonzero(np.any(push != 0, axis=-1))
    cut = np.flatnonzero(np.diff(pushed) > 2 * reach)
    out = push.copy()
    for a, b in zip(pushed[np.r_[0, cut + 1]], pushed[np.r_[cut, len(pushed) - 1]], strict=True):
        sl = slice(max(0, a - reach), min(len(push), b + reach + 1))
        out[sl] = _spread(push[sl], width, None if room is None else room[sl])
    return out


def _spread(push: np.ndarray, width: int, room: np.ndarray | None) -> np.ndarray:
    T = len(push)
    size = np.linalg.norm(push, axis=-1)
    pad_s = np.pad(size, width)
    pad_v = np.pad(push, ((width, width), (0, 0)))
    env = np.zeros(T)
    direction = np.zeros((T, 3))
    if room is None:
        bumps = [np.full(T, b) for b in _bump(width)]
    else:  # per push its own half-width: the bump of width w_k, zero beyond it
        w = np.pad(np.clip(room, 0, width), width).astype(float)
        bumps = []
        for k in range(2 * width + 1):
            wk, o = w[k : k + T], abs(k - width)
            u = o / (wk + 1)
            bumps.append(np.where(o <= wk, 1 - u**3 * (10 - 15 * u + 6 * u * u), 0.0))
    for k, b in enumerate(bumps):  # 2 width + 1 shifted copies, each over every frame
        env = np.maximum(env, pad_s[k : k + T] * b)
        direction += pad_v[k : k + T] * b[:, None]
    # the envelope of bumps has a corner where the largest bump changes; a short Gaussian rounds
    # it off, so that the pushed hand's speed has no step either (what it takes off a peak, the next
    # pass adds back)
    k = np.arange(-3 * SMOOTH, 3 * SMOOTH + 1)
    gauss = np.exp(-0.5 * (k / SMOOTH) ** 2)
    rounded = np.convolve(np.pad(env, 3 * SMOOTH, mode="edge"), gauss / gauss.sum(), mode="valid")
    if room is None:
        env = rounded
    else:  # next to the frames that must stay, the Gaussian would average the push with their zeros
        near = np.clip(np.asarray(room, float) / (3 * SMOOTH), 0.0, 1.0)
        env = near * rounded + (1 - near) * env
    length = np.linalg.norm(direction, axis=-1, keepdims=True)
    unit = direction / np.maximum(length, 1e-12)
    return np.where(length > 1e-9, unit * env[:, None], push)


def _candidates(rot: np.ndarray, root: np.ndarray, rig: Rig, frames: np.ndarray,
                pieces: PieceCache | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The frames (a subset of `frames`) where a hand may touch the other or the body at all: a
    sphere around each hand (from the wrist alone) against the other's and the solids' capsules;
    and for those frames, which of hand-hand, dom-body, ndom-body may touch ((n, 3) bool).
    `pieces`: each run of consecutive frames looked up there under the digest of its poses (the
    test is per frame)."""
    near = _near(rot, root, rig, frames) if pieces is None else _near_kept(rot, root, rig, frames, pieces)
    hit = near.any(axis=1)
    return frames[hit], near[hit]


def _near_kept(rot: np.ndarray, root: np.ndarray, rig: Rig, frames: np.ndarray,
               pieces: PieceCache) -> np.ndarray:
    if not len(frames):  # no run to look up (a run's key reads its first and last frame)
        return np.zeros((0, 3), bool)
    cut = np.flatnonzero(np.diff(frames) != 1) + 1
    bounds = np.concatenate([[0], cut, [len(frames)]])
    runs = list(zip(bounds[:-1], bounds[1:], strict=True))
    keys = [("near", digest(rot[frames[a] : frames[b - 1] + 1], root[frames[a] : frames[b - 1] + 1]))
            for a, b in runs]

    def compute(todo: list[int]) -> list[tuple[np.ndarray]]:
        at = [np.arange(*runs[r]) for r in todo]
        near = _near(rot, root, rig, frames[np.concatenate(at)])
        return [(part.copy(),) for part in np.split(near, np.cumsum([len(a) for a in at])[:-1])]

    near = np.zeros((len(frames), 3), bool)
    for (a, b), (value,) in zip(runs, pieces.get_many(keys, compute), strict=True):
        near[a:b] = value
    return near


def _near(rot: np.ndarray, root: np.ndarray, rig: Rig, frames: np.ndarray) -> np.ndarray:
    """(len(frames), 3) bool: which of hand-hand, dom-body, ndom-body may touch (see _candidates)."""
    body = rig.body
    every = len(frames) == len(rot)  # all frames: read the timeline itself, no copy
    pose = Pose(rig.skeleton, rot if every else rot[frames], root if every else root[frames], copy=False)
    pose.solve_many([rig.arm(s)["Hand"] for s in SIDES])  # both wrists' chains, a level at a time
    ball = {s: body.hand_sphere(pose, s) for s in SIDES}
    (cd, rd), (cn, rn) = ball["dom"], ball["ndom"]
    near = np.zeros((len(frames), 3), bool)
    near[:, 0] = np.linalg.norm(cd - cn, axis=-1) < rd + rn
    solids = body.solids(pose)
    if solids is not None:
        for k, s in enumerate(SIDES, start=1):
            centre, radius = ball[s]
            near[:, k] = np.any(point_gaps(centre, solids) < radius, axis=-1)
    return near


def _depths(pose: Pose, rig: Rig) -> np.ndarray:
    """(n, 3): how deep the hands overlap each other, and each hand (dom, ndom) the body, per frame
    of `pose` (0 where they do not)."""
    body = rig.body
    hands = {s: body.hand(pose, s) for s in SIDES}
    out = np.zeros((pose.frames, 3))
    out[:, 0] = contacts(hands["dom"], hands["ndom"]).deepest()[0]
    solids = body.solids(pose)
    if solids is not None:
        for k, side in enumerate(SIDES, start=1):
            out[:, k] = contacts(hands[side], solids).deepest()[0]
    return np.maximum(out, 0.0)


class _Allowance:
    """The overlaps (hand-hand, dom-body, ndom-body) each frame may keep, because the recording has
    them there: a recorded frame's own (none in our own rest pose); in the frames the transitions
    make up, those of the frames on either side, blended linearly across the gap. Measured on
    demand."""

    def __init__(self, recorded: Recorded | None, rig: Rig, T: int, pieces: PieceCache | None = None) -> None:
        self.recorded, self.rig, self.pieces = recorded, rig, pieces
        self.known = np.full((T, 3), np.nan)
        if recorded is None:
            self.known[:] = 0.0

    def at(self, frames: np.ndarray) -> np.ndarray:
        frames = np.asarray(frames, dtype=np.int64)
        todo = frames[np.isnan(self.known[frames, 0])]
        if len(todo):
            rec = self.recorded
            before, after = rec.neighbours(todo)
            need = np.unique(np.concatenate([before, after]))
            need = need[(need >= 0) & np.isnan(self.known[need, 0])]
            own = need[rec.source[need] == OWN]
            self.known[own] = 0.0
            need = need[rec.source[need] >= 0]
            if len(need):
                rot, root = rec.sample(need)
                self.known[need] = self._depths(rot, root)
            lo = np.where(before >= 0, before, after)
            hi = np.where(after >= 0, after, before)
            u = np.where(hi > lo, (todo - lo) / np.maximum(hi - lo, 1), 0.0)[:, None]
            none = lo < 0  # no recording anywhere (an empty plan): nothing to keep
            a = np.where(none[:, None], 0.0, self.known[np.maximum(lo, 0)])
            b = np.where(none[:, None], 0.0, self.known[np.maximum(hi, 0)])
            self.known[todo] = (1 - u) * a + u * b
        return self.known[frames]

    def _depths(self, rot: np.ndarray, root: np.ndarray) -> np.ndarray:
        """`_depths` of recorded poses, each frame looked up in `pieces` under its digest (the
        measure is per frame)."""
        if self.pieces is None:
            return _depths(Pose(self.rig.skeleton, rot, root, copy=False), self.rig)
        keys = [("depth", digest(rot[k], root[k])) for k in range(len(rot))]

        def compute(todo: list[int]) -> list[tuple[np.ndarray]]:
            depths = _depths(Pose(self.rig.skeleton, rot[todo], root[todo], copy=False), self.rig)
            return [(d.copy(),) for d in depths]

        out = np.empty((len(rot), 3))
        for k, (value,) in enumerate(self.pieces.get_many(keys, compute)):
            out[k] = value
        return out


def _pushes(rot: np.ndarray, root: np.ndarray, rig: Rig, frames: np.ndarray, allowed: np.ndarray,
            near: np.ndarray) -> dict[tuple[str, str], np.ndarray]:
    """Per (side, reason), the push (len(frames), 3) each hand needs in the given frames to overlap
    no more than `allowed` (len(frames), 3: hand-hand, dom-body, ndom-body); `near` (the same
    shape, from `_candidates`): where they may touch at all (a reason near in no frame is skipped)."""
    body = rig.body
    pose = Pose(rig.skeleton, rot[frames], root[frames], copy=False)
    hands = {s: body.hand(pose, s) for s in SIDES}
    solids = body.solids(pose)
    out: dict[tuple[str, str], np.ndarray] = {}
    axes = body.axes(pose)
    forward = None if axes is None else -axes[2]  # the hands part sideways or up and down, not into the body
    v = np.zeros((len(frames), 3))
    if near[:, 0].any():
        v = separation(hands["dom"], hands["ndom"], tolerance=TOLERANCE, within=forward, way="away",
                       stride=STRIDE, allowance=allowed[:, 0])
    out[("dom", "hand-hand")], out[("ndom", "hand-hand")] = 0.5 * v, -0.5 * v
    if solids is not None:
        for k, side in enumerate(SIDES, start=1):
            if not near[:, k].any():
                out[(side, "hand-body")] = np.zeros((len(frames), 3))
                continue
            out[(side, "hand-body")] = separation(hands[side], solids, tolerance=TOLERANCE,
                                                  within=_stretched(pose, rig, side), stride=STRIDE,
                                                  allowance=allowed[:, k])
    return out


def _stretched(pose: Pose, rig: Rig, side: str) -> np.ndarray:
    """(T, 3): the shoulder-to-wrist direction where the arm is (nearly) straight, fading to zero as
    it bends: a push out of the body then goes across the arm, which can move that way, not along
    it, which it cannot."""
    arm = rig.arm(side)
    s, w = pose.position(arm["UpperArm"]), pose.position(arm["Hand"])
    l1, l2 = arm_lengths(rig, side)
    d = np.linalg.norm(w - s, axis=-1, keepdims=True)
    straight = np.clip((d / (l1 + l2) - 0.9) / 0.06, 0.0, 1.0)
    return (w - s) / np.maximum(d, 1e-9) * straight


def _room(edited: np.ndarray) -> np.ndarray:
    """(T,) per edited frame how many frames lie between it and the nearest frame that is not edited
    (a timeline's end does not count); 0 for the others."""
    T = len(edited)
    idx = np.arange(T)
    kept = ~edited
    before = np.maximum.accumulate(np.where(kept, idx, -(10 * T)))
    after = np.minimum.accumulate(np.where(kept, idx, 11 * T)[::-1])[::-1]
    return np.where(edited, np.minimum(idx - before, after - idx) - 1, 0)


def keep_hands_apart(rot: np.ndarray, root: np.ndarray, rig: Rig, fps: float,
                     recorded: Recorded | None = None, pieces: PieceCache | None = None) -> list[Adjustment]:
    """See the module docstring. Edits `rot` in place; returns what it moved. With `recorded`, only
    its edited frames move, and only as far as the overlaps exceed the recording's own there;
    without, every frame may move and no overlap is allowed. `pieces` (pieces.py): the per-frame
    tests (which frames come near, the recordings' own overlaps) kept from earlier calls; the pushes
    themselves are computed whole (a pass's pushes depend on every frame it looks at)."""
    if not all(rig.arm_ready(s) for s in SIDES):
        return []
    T = len(rot)
    width = max(1, round(SPREAD * fps))
    sk = rig.skeleton
    touched = np.zeros(T, bool)
    reasons: dict[tuple[str, str], np.ndarray] = {}
    hands = {s: rig.arm(s)["Hand"] for s in SIDES}
    before: dict[str, np.ndarray] = {}
    editable = np.ones(T, bool) if recorded is None else recorded.edited
    room = None if recorded is None else _room(editable)
    allowance = _Allowance(recorded, rig, T, pieces)
    frames, near = _candidates(rot, root, rig, np.flatnonzero(editable), pieces)
    for _ in range(PASSES):
        if not len(frames):
            break
        pushes = _pushes(rot, root, rig, frames, allowance.at(frames), near)
        moved = False
        for side in SIDES:
            need = sum((v for (s, _), v in pushes.items() if s == side), np.zeros((len(frames), 3)))
            if not np.any(np.linalg.norm(need, axis=-1) > TOLERANCE):
                continue
            full = np.zeros((T, 3))
            full[frames] = need
            for (s, reason), v in pushes.items():
                if s == side and np.any(v):
                    hit = np.zeros(T, bool)
                    hit[frames] = np.linalg.norm(v, axis=-1) > TOLERANCE
                    reasons[(side, reason)] = reasons.get((side, reason), np.zeros(T, bool)) | hit
            eased = spread(full, width, room)
            eased[~editable] = 0.0
            live = np.flatnonzero(np.linalg.norm(eased, axis=-1) > 1e-6)
            sub = Pose(sk, rot[live], root[live])
            if side not in before:
                before[side] = np.full((T, 3), np.nan)
            first_time = np.isnan(before[side][live, 0])
            before[side][live[first_time]] = sub.position(hands[side])[first_time]
            runs = np.cumsum(np.r_[True, np.diff(live) != 1])
            wrist_before = sub.rotations[:, hands[side]].copy()
            reach(sub, rig, side, sub.position(hands[side]) + eased[live], segments=runs, keep_swivel=True)
            # the hand keeps its orientation in the world, unless that bends the wrist beyond its range
            fixed, clamped = clamp_wrist(Rotation.from_quat(sub.rotations[:, hands[side]]),
                                         Rotation.from_quat(wrist_before), sk.offsets[hands[side]])
            if clamped:
                sub.set_local(hands[side], fixed)
            rot[live] = sub.rotations
            touched[live] = True
            moved = True
        if not moved:
            break
        # the next pass looks again at what was moved (a pushed hand may meet the other)
        frames, near = _candidates(rot, root, rig, np.flatnonzero(touched))
    return _report(rot, root, rig, before, reasons)


def _report(rot: np.ndarray, root: np.ndarray, rig: Rig, before: dict[str, np.ndarray],
            reasons: dict[tuple[str, str], np.ndarray]) -> list[Adjustment]:
    """Runs of frames whose wrist moved, per hand and reason (each with the frames that needed it)."""
    out = []
    for side, start in before.items():
        frames = np.flatnonzero(~np.isnan(start[:, 0]))
        after = Pose(rig.skeleton, rot[frames], root[frames], copy=False).position(rig.arm(side)["Hand"])
        moved = np.zeros(len(start))
        moved[frames] = np.linalg.norm(after - start[frames], axis=-1)
        edges = np.flatnonzero(np.diff(np.concatenate([[0], (moved > 1e-6).astype(int), [0]])))
        for (s, reason), hit in sorted(reasons.items()):
            if s != side:
                continue
            for a, b in zip(edges[::2], edges[1::2] - 1, strict=True):
                needed = a + np.flatnonzero(hit[a : b + 1])
                if len(needed):
                    out.append(Adjustment(side, reason, int(a), int(b), float(moved[a : b + 1].max()),
                                          moved[a : b + 1].copy(), needed))
    return out
