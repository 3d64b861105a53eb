"""Plan + dictionary -> one Motion: retime each row, inflect it, compose the timeline, fill the gaps."""

from __future__ import annotations

import math
import pickle
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from ..dictionary.base import Dictionary
from ..face import ARKIT_BLENDSHAPES
from ..gloss import GlossRef
from ..limits import LimitExceeded
from ..motion import Annotation, Motion
from ..timeline.plan import Plan, PlannedRow
from .contact import Adjustment, keep_hands_apart
from .inflect import apply_inflections
from .madeup import guard_made_up
from .mirror import mirror_motion, mirror_points
from .pieces import PieceCache, digest
from .pose import Pose
from .recorded import MADE, OWN, Recorded
from .report import capped
from .resample import clip_times, sample_many
from .rest import REST_GLOSS, rest_pose
from .rig import Rig
from .rowcache import RowCache
from .transitions import blend_windows, fill_gaps

if TYPE_CHECKING:
    from ..nonmanual.spans import Span

MIN_BLEND = 0.05  # s: the shortest transition; rows that meet are blended over their first frames
LEAD_IN_MIN = 0.2  # s: with less time before the first row, it starts in its own first pose
LEAD_OUT = 0.5  # s: the return to the rest pose after the last row (the motion ends this much later)


@dataclass(frozen=True)
class RealizeOptions:
    fps: float = 60.0
    mirror: bool = False  # left-handed signer: the sides swap
    lead_out: float = LEAD_OUT  # s after the last row to return to the rest pose (0: hold the last pose)
    max_frame_joints: int | None = None  # refuse (LimitExceeded) a motion bigger than frames x joints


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
    spans: tuple[tuple[int, int], ...] = ()  # output frames (first, last) of each annotation
    nonmanuals: tuple[Span, ...] = ()  # the non-manual spans realised (converter/nonmanual)
    adjustments: tuple[Adjustment, ...] = ()  # frames the hand-contact guard moved (contact.py)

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
        spans = self.spans or [row_frames(a, fps) for a in self.motion.annotations]
        for a, (first, last) in zip(self.motion.annotations, spans, strict=True):
            times = np.arange(first, last + 1) / fps
            for side in sides:
                after = wrist[side][first : last + 1]
                hit = known.get((a.row, side, float(times[0])))
                before = hit.before if hit is not None else after
                out.append(HandPath(a.row, side, times, before, after))
        return out


def row_frames(row: PlannedRow | Annotation, fps: float) -> tuple[int, int]:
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
    positions = clip_times(times, start, end, clip.frames)
    return sample_many([clip], np.zeros(len(times), dtype=np.int64), positions)


def _spans(rows: list[PlannedRow], fps: float) -> np.ndarray:
    """(R, 2) first/last output frame per row; a frame two rows share belongs to the earlier one."""
    out = np.empty((len(rows), 2), dtype=np.int64)
    prev_last = -1
    for k, row in enumerate(rows):
        f0, f1 = row_frames(row, fps)
        f0 = max(f0, prev_last + 1)
        f1 = max(f1, f0)
        out[k] = f0, f1
        prev_last = f1
    return out


def _sample_rows(rows, spans, dictionary, fps, rot, root, face, recorded: Recorded,
                 cache: RowCache | None = None) -> None:
    """Every row that plays a clip, retimed onto its frames (holds are filled later); `recorded`
    learns which clip frame each output frame plays. Each row is sampled on its own clip (the rows of
    one gloss in one call), so a row's frames depend on that row alone and `cache` (rowcache.py) can
    hand back what an earlier call made."""
    playing = [k for k, r in enumerate(rows) if not (r.hold or r.gloss is None)]
    if not playing:
        return
    clips: list[Motion] = []
    index: dict[GlossRef, int] = {}
    for k in playing:
        g = rows[k].gloss
        if g not in index:
            index[g] = len(clips)
            clips.append(_clip(dictionary, g, rows[k].row))
    if cache is not None:
        cache.bind(dictionary)
    todo: dict[GlossRef, list[int]] = {}
    for k in playing:
        row, (f0, f1) = rows[k], spans[k]
        hit = cache.get(_row_key(row, f0, f1, fps)) if cache is not None else None
        if hit is None:
            todo.setdefault(row.gloss, []).append(k)
        else:
            _place(hit, f0, f1, index[row.gloss], rot, root, face, recorded)
    for gloss, ks in todo.items():  # the rows of one gloss: one call on its clip
        clip = clips[index[gloss]]
        first, last = spans[ks, 0], spans[ks, 1]
        n = last - first + 1
        rk = np.repeat(np.arange(len(ks)), n)
        frames = np.repeat(first, n) + (np.arange(len(rk)) - np.repeat(np.cumsum(n) - n, n))
        start = np.array([rows[k].start for k in ks])[rk]
        end = np.array([rows[k].end for k in ks])[rk]
        positions = clip_times(frames / fps, start, end, clip.frames)
        r, t, f = sample_many([clip], np.zeros(len(frames), dtype=np.int64), positions)
        bounds = np.concatenate([[0], np.cumsum(n)])
        for j, k in enumerate(ks):
            sl = slice(bounds[j], bounds[j + 1])
            value = (r[sl], t[sl], f[sl], positions[sl])
            if cache is not None:
                value = tuple(a.copy() for a in value)  # its own arrays, not views of the batch
                cache.put(_row_key(rows[k], *spans[k], fps), value)
            _place(value, *spans[k], index[gloss], rot, root, face, recorded)
    recorded.clips.extend(clips)


def _row_key(row: PlannedRow, first: int, last: int, fps: float) -> tuple:
    """What a row's sampled frames depend on (rowcache.py)."""
    return ("row", row.gloss, float(row.start), float(row.end), int(first), int(last), float(fps))


def _place(value, first: int, last: int, clip: int, rot, root, face, recorded: Recorded) -> None:
    sl = slice(first, last + 1)
    rot[sl], root[sl], face[sl], recorded.position[sl] = value
    recorded.source[sl] = clip


def _edit_row(k, rows, spans, dictionary, rig, fps, rot, root, face, warnings, paths,
              recorded: Recorded, pieces: PieceCache | None = None) -> None:
    """Holds, arm overrides and inflections of one row, on the timeline in place (rows in order);
    the frames they write are marked edited in `recorded` (a hold stands for the frame it holds)."""
    row = rows[k]
    f0, f1 = spans[k]
    sl = slice(f0, f1 + 1)
    prev = spans[k - 1][1] if k > 0 else None
    if row.hold or row.gloss is None:
        if prev is None:
            raise ValueError(f"row {row.row}: <HOLD> needs a previous row to hold")
        rot[sl], root[sl], face[sl] = rot[prev], root[prev], face[prev]
        recorded.source[sl], recorded.position[sl] = recorded.source[prev], recorded.position[prev]
        recorded.edited[sl] = True
    if row.arms:
        recorded.edited[sl] = True
    for arm in row.arms:
        joints = rig.arm_joints(arm.side)
        if arm.hold or arm.gloss is None:
            if prev is None:
                raise ValueError(f"row {row.row}: {arm.side}arm <HOLD> needs a previous row to hold")
            rot[sl, joints] = rot[prev, joints]
        else:
            # The arm plays over its own span (a compound's whole row), sampled at this part's frames.
            start, end = (arm.start, arm.end) if arm.end > arm.start else (row.start, row.end)
            arm_rot, _, _ = _retimed(_clip(dictionary, arm.gloss, row.row), start, end, f0, f1, fps)
            rot[sl, joints] = arm_rot[:, joints]
    if row.inflections and _inflect(row, f0, sl, dictionary, rig, fps, rot, root, warnings, paths, pieces):
        recorded.edited[sl] = True


def _inflect(row, first, sl, dictionary, rig, fps, rot, root, warnings, paths,
             pieces: PieceCache | None) -> bool:
    """A row's inflections on its frames `sl` of the timeline, in place; whether any was applied.
    With `pieces`: looked up under the digest of the row's frames before them (its recording, or
    what a hold or an arm override put there) and its inflections."""
    baseline = Pose(dictionary.skeleton, rot[sl], root[sl])
    key = None
    if pieces is not None:
        groups = tuple(sorted((g, tuple(float(v) for v in values)) for g, values in row.inflections.items()))
        key = ("inflect", digest(rot[sl], root[sl]), row.row, groups)
        hit = pieces.get(key)
        if hit is not None:
            said, done = pickle.loads(hit[1].tobytes())
            warnings.extend(said)
            if done:
                rot[sl] = hit[0]
                _record_paths(row, first, fps, baseline, rig, done, paths)
            return bool(done)
    pose = baseline.copy()
    said: list[dict] = []
    done = apply_inflections(pose, baseline, rig, row.inflections, row.row, said)
    warnings.extend(said)
    if key is not None:
        pieces.put(key, (pose.rotations.copy(), np.frombuffer(pickle.dumps((said, done)), np.uint8)))
    if done:
        rot[sl] = pose.rotations
        _record_paths(row, first, fps, baseline, rig, done, paths)
    return bool(done)


def _gap_bounds(spans: np.ndarray, fps: float) -> tuple[np.ndarray, np.ndarray]:
    """Where each transition runs: from a row's last frame to the next row's first. Rows that meet with
    (almost) no gap would jump from one pose to the other; there the transition borrows the next
    row's first frames, up to MIN_BLEND seconds in all (keeping two of its frames)."""
    ends, starts = spans[:-1, 1].copy(), spans[1:, 0].copy()
    want = math.ceil(MIN_BLEND * fps)
    borrow = np.clip(want - (starts - ends - 1), 0, np.maximum(spans[1:, 1] - spans[1:, 0] - 1, 0))
    return ends, starts + borrow


def _rest_ends(spans, dictionary, rig, fps, rot, root, face, recorded: Recorded) -> np.ndarray:
    """Lead-in and lead-out: the rest pose at the first frame (when the first row leaves LEAD_IN_MIN
    before it) and at the last (when the timeline runs on after the last row), as one-frame rows
    the transitions join like any other; otherwise the first and last rows' poses are held.
    Returns the spans with these rest rows."""
    first, last, end = int(spans[0, 0]), int(spans[-1, 1]), len(rot) - 1
    rest_rot, rest_root, rest_face = rest_pose(dictionary, rig, rot[first], root[first])
    joined = [spans]
    # held first and last poses (rest frames replace them below)
    for values in (rot, root, face, recorded.source, recorded.position, recorded.edited):
        values[:first] = values[first]
        values[last + 1 :] = values[last]
    # the rest pose is the rest gesture's recorded first frame where the dictionary has one (played
    # as recorded, like a row of that gesture), else a pose of our own
    rest, at = OWN, 0.0
    if REST_GLOSS in dictionary and np.array_equal(rest_rot, dictionary.clip(REST_GLOSS).rotations[0]):
        recorded.clips.append(dictionary.clip(REST_GLOSS))
        rest = len(recorded.clips) - 1
    ends = []
    if first >= LEAD_IN_MIN * fps:
        rot[0], root[0], face[0] = rest_rot, rest_root, rest_face
        joined.insert(0, np.array([[0, 0]]))
        ends.append(0)
    if end > last + 1:
        rot[end], root[end], face[end] = rest_rot, rest_root, rest_face
        joined.append(np.array([[end, end]]))
        ends.append(end)
    recorded.source[ends], recorded.position[ends], recorded.edited[ends] = rest, at, rest == OWN
    return np.concatenate(joined)


def _arm_chain(rig: Rig) -> np.ndarray:
    """(J,) bool: the clavicles, upper arms and forearms, whose carried swing transitions bound."""
    out = np.zeros(rig.skeleton.joint_count, bool)
    for side in ("dom", "ndom"):
        arm = rig.arm(side)
        out[[arm[k] for k in ("Shoulder", "UpperArm", "LowerArm") if arm[k] is not None]] = True
    return out


def _made_up(total: int, after: np.ndarray, before: np.ndarray) -> np.ndarray:
    """(total,) bool: the frames strictly between after[g] and before[g] for every g (the frames the
    transitions wrote)."""
    mark = np.zeros(total + 1, dtype=np.int64)
    ok = before - after > 1
    np.add.at(mark, after[ok] + 1, 1)
    np.add.at(mark, before[ok], -1)
    return np.cumsum(mark[:-1]) > 0


def _record_paths(row, first, fps, baseline, rig, done, paths) -> None:
    times = (first + np.arange(baseline.frames)) / fps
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


def _annotation(row: PlannedRow) -> Annotation:
    return Annotation(
        row=row.row, gloss=row.text, start=row.start, end=row.end, hold=row.hold,
        part_of=row.row if row.part is not None else None,
        inflections=tuple(g for g in row.inflections), nonmanuals=tuple(row.nonmanuals.items()),
        arms=tuple((a.side, a.text, a.hold) for a in row.arms),
    )


def _total_frames(spans: np.ndarray, duration: float, fps: float, lead_out: float) -> int:
    if not len(spans):
        return 1  # an empty plan: the rest pose
    total = int(max(spans[-1, 1] + 1, math.floor(duration * fps + 1e-6) + 1))
    return total + round(max(lead_out, 0.0) * fps)


def output_frames(plan: Plan, fps: float, lead_out: float = LEAD_OUT) -> int:
    """The frames `realize` will produce for `plan` at `fps` (computed from the plan alone: cheap)."""
    rows = sorted(plan.rows, key=lambda r: (r.start, r.part or 0))
    spans = _spans(rows, fps) if rows else np.zeros((0, 2), dtype=np.int64)
    return _total_frames(spans, plan.duration, fps, lead_out)


def check_output_size(plan: Plan, fps: float, joints: int, max_frame_joints: int,
                      lead_out: float = LEAD_OUT) -> int:
    """Raise `LimitExceeded("frames-x-joints", ...)` when realising `plan` at `fps` on a skeleton of
    `joints` joints would make more than `max_frame_joints` frames x joints (the size of every array
    of the motion, and of what the writers write); else return the frame count. Nothing is allocated."""
    frames = output_frames(plan, fps, lead_out)
    size = frames * joints
    if size > max_frame_joints:
        limit_s = max_frame_joints / (joints * fps)
        raise LimitExceeded(
            "frames-x-joints", max_frame_joints, size,
            f"the animation would have {frames} frames x {joints} joints = {size}, more than the "
            f"{max_frame_joints} allowed ({plan.duration:.1f} s at {fps:g} fps; the limit is about "
            f"{limit_s:.0f} s at this frame rate)",
            "lower the frame rate, or split the MMS into shorter ones")
    return frames


def realize(plan: Plan, dictionary: Dictionary, options: RealizeOptions | None = None,
            cache: RowCache | None = None, pieces: PieceCache | None = None) -> RealizeResult:
    """Realise a plan on the dictionary's skeleton (see docs/realization.md). `cache`: per-row work
    kept from earlier calls (rowcache.py); `pieces`: the transitions' and guards' pieces kept from
    earlier calls (pieces.py); the result is the same with or without them."""
    options = options or RealizeOptions()
    fps = float(options.fps)
    if not fps > 0 or not math.isfinite(fps):
        raise ValueError(f"fps must be a positive number, got {options.fps}")
    skeleton = dictionary.skeleton
    rig = Rig(skeleton) if pieces is None else pieces.rig(dictionary)
    warnings: list[dict] = []
    paths: list[HandPath] = []
    if not plan.rows:
        motion = Motion.rest(skeleton, 1, fps)
        return RealizeResult(motion, warnings)
    rows = sorted(plan.rows, key=lambda r: (r.start, r.part or 0))
    spans = _spans(rows, fps)
    J = skeleton.joint_count
    if options.max_frame_joints is not None:  # before any frame-sized array exists
        check_output_size(plan, fps, J, options.max_frame_joints, options.lead_out)
    total = _total_frames(spans, plan.duration, fps, options.lead_out)
    rot = np.empty((total, J, 4))
    root = np.empty((total, 3))
    face = np.empty((total, len(ARKIT_BLENDSHAPES)))
    recorded = Recorded.empty(total)
    _sample_rows(rows, spans, dictionary, fps, rot, root, face, recorded, cache)
    for k in range(len(rows)):
        _edit_row(k, rows, spans, dictionary, rig, fps, rot, root, face, warnings, paths, recorded, pieces)
    joined = _rest_ends(spans, dictionary, rig, fps, rot, root, face, recorded)
    ends, starts = _gap_bounds(joined, fps)
    lead, trail = blend_windows(rot, ends, starts, joined[:-1, 0], joined[1:, 1], fps)
    fill_gaps(rot, root, face, ends, starts, joined[:-1, 1] > joined[:-1, 0], starts < joined[1:, 1], fps,
              lead, trail, _arm_chain(rig), pieces)
    # Non-manuals on the joined body: a span runs on through the gaps between its rows (a shake keeps
    # shaking, the eyes keep following the hand), so it is layered once the gaps are filled.
    from ..nonmanual.layer import BODY_CHANNELS, layer_nonmanuals  # it builds on this package's Pose, Rig

    layered = layer_nonmanuals(rows, rig, fps, rot, root, face, warnings)
    for span in layered:  # a turn of the head or hips is ours too (the face moves no hand)
        if span.channel in BODY_CHANNELS:
            recorded.edited[span.frames(fps, len(rot))] = True
    made = _made_up(len(rot), ends - lead, starts + trail)
    recorded.source[made], recorded.edited[made] = MADE, True
    guard_made_up(rot, root, rig, np.flatnonzero(made), np.flatnonzero(~made), fps, pieces)
    adjustments = keep_hands_apart(rot, root, rig, fps, recorded, pieces)
    motion = Motion(skeleton, fps, rot, root, face, annotations=tuple(_annotation(r) for r in rows))
    lines = {r.row: r.line for r in plan.rows if r.line}
    for w in warnings:
        w["line"] = lines.get(w["row"], w["line"])
    warnings = capped(warnings)
    if options.mirror:
        motion = mirror_motion(motion, rig)
        paths = [HandPath(p.row, p.side, p.times, mirror_points(p.before), mirror_points(p.after))
                 for p in paths]
    spans_t = tuple((int(a), int(b)) for a, b in spans)
    return RealizeResult(motion, warnings, tuple(paths), options.mirror, spans_t, layered,
                         tuple(adjustments))
