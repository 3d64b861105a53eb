"""Plan + dictionary -> one Motion: retime each row, inflect it, compose the timeline, fill the gaps."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..dictionary.base import Dictionary
from ..face import ARKIT_BLENDSHAPES
from ..gloss import GlossRef
from ..motion import Annotation, Motion
from ..timeline.plan import Plan, PlannedRow
from .inflect import apply_inflections
from .mirror import mirror_motion, mirror_points
from .pose import Pose
from .resample import clip_times, resample
from .rig import Rig
from .transitions import fill_gap, fill_gap_linear


@dataclass(frozen=True)
class RealizeOptions:
    fps: float = 60.0
    mirror: bool = False  # left-handed signer: the sides swap


@dataclass(frozen=True)
class HandPath:
    """One row's wrist path (world, metres), before and after inflection, at the output frames."""

    row: int
    side: str  # "dom" or "ndom"
    times: np.ndarray  # (n,) seconds
    before: np.ndarray  # (n, 3)
    after: np.ndarray  # (n, 3)

    def to_dict(self) -> dict:
        return {
            "row": self.row, "side": self.side, "times": np.round(self.times, 5).tolist(),
            "before": np.round(self.before, 5).tolist(), "after": np.round(self.after, 5).tolist(),
        }


@dataclass(frozen=True)
class RealizeResult:
    """`hand_paths`: per row and side, the wrist path before and after inflection (computed on first
    use: one FK over the whole motion)."""

    motion: Motion
    warnings: list[dict] = field(default_factory=list)
    inflected_paths: tuple[HandPath, ...] = ()  # rows whose wrists an inflection moved
    mirrored: bool = False

    @cached_property
    def hand_paths(self) -> list[HandPath]:
        rig = Rig(self.motion.skeleton)
        sides = {s: rig.arm(s)["Hand"] for s in ("dom", "ndom")}
        sides = {s: j for s, j in sides.items() if j is not None}
        if not sides or not self.motion.annotations:
            return []
        if self.mirrored:  # after mirroring, the dominant hand is the left one
            sides = {s: int(rig.mirror_map[j]) for s, j in sides.items()}
        pose = Pose(self.motion.skeleton, self.motion.rotations, self.motion.root_translation)
        wrist = {s: pose.position(j) for s, j in sides.items()}
        known = {(p.row, p.side, float(p.times[0])): p for p in self.inflected_paths}
        out = []
        fps = self.motion.fps
        for a in self.motion.annotations:
            first = math.ceil(a.start * fps - 1e-6)
            last = max(first, math.floor(a.end * fps + 1e-6))
            times = np.arange(first, last + 1) / fps
            for side in sides:
                after = wrist[side][first : last + 1]
                hit = known.get((a.row, side, float(times[0])))
                before = hit.before if hit is not None else after
                out.append(HandPath(a.row, side, times, before, after))
        return out


@dataclass
class _Segment:
    row: PlannedRow
    first: int  # output frame index of the row's first frame
    rotations: np.ndarray  # (n, J, 4)
    root: np.ndarray  # (n, 3)
    face: np.ndarray  # (n, 52)

    @property
    def last(self) -> int:
        return self.first + len(self.rotations) - 1


def row_frames(row: PlannedRow, fps: float) -> tuple[int, int]:
    """First and last output frame of a row (frame k at k / fps); at least one frame."""
    first = math.ceil(row.start * fps - 1e-6)
    last = max(first, math.floor(row.end * fps + 1e-6))
    return first, last


def _clip(dictionary: Dictionary, gloss: GlossRef, row: int) -> Motion:
    try:
        clip = dictionary.clip(gloss)
    except KeyError:
        raise ValueError(f"row {row}: gloss {gloss} is not in dictionary {dictionary.name}") from None
    if clip.skeleton.joint_count != dictionary.skeleton.joint_count:
        raise ValueError(f"row {row}: clip {gloss} is not on the dictionary's skeleton")
    return clip


def _retimed(clip: Motion, start: float, end: float, first: int, last: int, fps: float):
    times = np.arange(first, last + 1) / fps
    return resample(clip, clip_times(times, start, end, clip))


def _segment(row: PlannedRow, previous: _Segment | None, dictionary: Dictionary, rig: Rig, fps: float,
             warnings: list[dict], paths: list[HandPath]) -> _Segment:
    first, last = row_frames(row, fps)
    n = last - first + 1
    J = dictionary.skeleton.joint_count
    if row.hold or row.gloss is None:
        if previous is None:
            raise ValueError(f"row {row.row}: <HOLD> needs a previous row to hold")
        rot = np.broadcast_to(previous.rotations[-1], (n, J, 4)).copy()
        root = np.broadcast_to(previous.root[-1], (n, 3)).copy()
        face = np.broadcast_to(previous.face[-1], (n, len(ARKIT_BLENDSHAPES))).copy()
    else:
        clip = _clip(dictionary, row.gloss, row.row)
        rot, root, face = _retimed(clip, row.start, row.end, first, last, fps)
    for arm in row.arms:
        joints = rig.arm_joints(arm.side)
        if arm.hold or arm.gloss is None:
            if previous is None:
                raise ValueError(f"row {row.row}: {arm.side}arm <HOLD> needs a previous row to hold")
            rot[:, joints] = previous.rotations[-1, joints]
        else:
            # The arm plays over its own span (a compound's whole row), sampled at this part's frames.
            start, end = (arm.start, arm.end) if arm.end > arm.start else (row.start, row.end)
            arm_rot, _, _ = _retimed(_clip(dictionary, arm.gloss, row.row), start, end, first, last, fps)
            rot[:, joints] = arm_rot[:, joints]
    if row.inflections:
        baseline = Pose(dictionary.skeleton, rot, root)
        pose = baseline.copy()
        done = apply_inflections(pose, baseline, rig, row.inflections, row.row, warnings)
        if done:
            rot = pose.rotations
            _record_paths(row, first, fps, baseline, pose, rig, done, paths)
    return _Segment(row, first, rot, root, face)


def _record_paths(row, first, fps, baseline, pose, rig, done, paths) -> None:
    times = (first + np.arange(pose.frames)) / fps
    for side in ("dom", "ndom"):
        if not any(g.startswith(side + "hand") or g == "torsoreloc" or g.startswith(side + "shoulder")
                   for g in done):
            continue
        hand = rig.arm(side)["Hand"]
        if hand is None:
            continue
        before = baseline.position(hand).copy()
        # "after" comes from the composed (and possibly mirrored) motion in RealizeResult.hand_paths
        paths.append(HandPath(row.row, side, times, before, before))


def _compose(segments: list[_Segment], total: int, J: int, fps: float):
    rot = np.empty((total, J, 4))
    root = np.empty((total, 3))
    face = np.empty((total, len(ARKIT_BLENDSHAPES)))
    first = segments[0]
    # Before the first row: its first pose.
    rot[: first.first] = first.rotations[0]
    root[: first.first] = first.root[0]
    face[: first.first] = first.face[0]
    for k, seg in enumerate(segments):
        rot[seg.first : seg.last + 1] = seg.rotations
        root[seg.first : seg.last + 1] = seg.root
        face[seg.first : seg.last + 1] = seg.face
        if k + 1 == len(segments):
            rot[seg.last + 1 :] = seg.rotations[-1]
            root[seg.last + 1 :] = seg.root[-1]
            face[seg.last + 1 :] = seg.face[-1]
            continue
        nxt = segments[k + 1]
        gap = nxt.first - seg.last - 1
        if gap <= 0:
            continue
        sl = slice(seg.last + 1, nxt.first)
        rot[sl] = fill_gap(seg.rotations, nxt.rotations, gap, fps)
        root[sl] = fill_gap_linear(seg.root, nxt.root, gap, fps)
        face[sl] = np.clip(fill_gap_linear(seg.face, nxt.face, gap, fps), 0.0, 1.0)
    return rot, root, face


def _annotation(row: PlannedRow) -> Annotation:
    return Annotation(
        row=row.row, gloss=row.text, start=row.start, end=row.end, hold=row.hold,
        part_of=row.row if row.part is not None else None,
        inflections=tuple(g for g in row.inflections),
    )


def realize(plan: Plan, dictionary: Dictionary, options: RealizeOptions | None = None) -> RealizeResult:
    """Realise a plan on the dictionary's skeleton (see docs/realization.md)."""
    options = options or RealizeOptions()
    fps = float(options.fps)
    if not fps > 0 or not math.isfinite(fps):
        raise ValueError(f"fps must be a positive number, got {options.fps}")
    skeleton = dictionary.skeleton
    rig = Rig(skeleton)
    warnings: list[dict] = []
    paths: list[HandPath] = []
    if not plan.rows:
        motion = Motion.rest(skeleton, 1, fps)
        return RealizeResult(motion, warnings)
    segments: list[_Segment] = []
    for row in sorted(plan.rows, key=lambda r: (r.start, r.part or 0)):
        segments.append(_segment(row, segments[-1] if segments else None, dictionary, rig, fps,
                                 warnings, paths))
    total = max(segments[-1].last + 1, math.floor(plan.duration * fps + 1e-6) + 1)
    rot, root, face = _compose(segments, total, skeleton.joint_count, fps)
    motion = Motion(skeleton, fps, rot, root, face,
                    annotations=tuple(_annotation(s.row) for s in segments))
    lines = {r.row: r.line for r in plan.rows if r.line}
    for w in warnings:
        w["line"] = lines.get(w["row"], w["line"])
    if options.mirror:
        motion = mirror_motion(motion, rig)
        paths = [HandPath(p.row, p.side, p.times, mirror_points(p.before), mirror_points(p.after))
                 for p in paths]
    return RealizeResult(motion, warnings, tuple(paths), options.mirror)
