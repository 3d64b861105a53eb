"""All non-manual channels on a composed timeline, over the frames their spans touch: hips (the
body moves, feet planted), head (gaze's share of the turn, then nods and shakes), eyes (aimed in
the final head), face (expressions and markers). Each step edits only the frames where its own
spans are on, so every other frame keeps its values exactly."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..quat import quat_exp, quat_mul
from ..realize.pose import Pose
from ..realize.report import warning
from ..realize.rig import Rig
from .face import layer_face
from .gaze import Eyes, aim_eyes, head_share
from .head import oscillation, turn_head
from .hips import apply_hips
from .spans import Envelope, Span, build_spans

FACE_CHANNELS = ("emotion", "brows", "eyes", "mouth")
BODY_CHANNELS = ("hips", "head", "gaze")  # the channels that turn joints (the others: the face)


def layer_nonmanuals(rows: Sequence[object], rig: Rig, fps: float, rot: np.ndarray, root: np.ndarray,
                     face: np.ndarray, warnings: list[dict]) -> tuple[Span, ...]:
    """Realise the rows' non-manual spans on rotations (T, J, 4), root (T, 3) and face (T, 52), in
    place. Returns the spans."""
    spans = build_spans(rows)
    if not spans:
        return ()
    total = len(rot)
    times = np.arange(total) / fps

    def on(*channels: str) -> tuple[list[Span], np.ndarray]:
        """The spans of some channels, and the frames where at least one of them is on."""
        chosen = [s for s in spans if s.channel in channels]
        if not chosen:
            return chosen, np.zeros(0, dtype=np.int64)
        hit = []
        for s in chosen:
            near = s.frames(fps, total)
            hit.append(near[s.envelope_at(times[near]).at])
        return chosen, np.unique(np.concatenate(hit))

    def envelopes(chosen: list[Span], frames: np.ndarray) -> list[Envelope]:
        return [s.envelope_at(times[frames]) for s in chosen]

    hips, at = on("hips")
    if len(at):
        pose = apply_hips(Pose(rig.skeleton, rot[at], root[at]), rig, hips, envelopes(hips, at), warnings)
        rot[at], root[at] = pose.rotations, pose.root
    moving, at = on("head", "gaze")
    if len(at) and rig.joint("head") is None:
        warnings.append(warning("unsupported", moving[0].rows[0], "head and gaze: this rig has no head role",
                                moving[0].channel))
    elif len(at):
        _head_and_eyes(moving, envelopes(moving, at), times[at], at, rig, rot, root, face)
    expressions, at = on(*FACE_CHANNELS)
    if len(at):
        sub = face[at]
        layer_face(sub, expressions, envelopes(expressions, at))
        face[at] = sub
    return tuple(spans)


def _head_and_eyes(spans: list[Span], env: list[Envelope], times: np.ndarray, at: np.ndarray, rig: Rig,
                   rot: np.ndarray, root: np.ndarray, face: np.ndarray) -> None:
    pose = Pose(rig.skeleton, rot[at], root[at])
    sub_face = face[at]
    eyes = Eyes(rig)
    gaze = [(s, e) for s, e in zip(spans, env, strict=True) if s.channel == "gaze"]
    head = [(s, e) for s, e in zip(spans, env, strict=True) if s.channel == "head"]
    delta = np.tile([0.0, 0.0, 0.0, 1.0], (len(at), 1))
    if gaze:
        delta = head_share([s for s, _ in gaze], [e for _, e in gaze], pose, rig, eyes, sub_face)
    if head:
        delta = quat_mul(delta, quat_exp(oscillation([s for s, _ in head], [e for _, e in head], times)))
    turn_head(pose, rig, delta)
    if gaze:
        aim_eyes([s for s, _ in gaze], [e for _, e in gaze], pose, rig, eyes, sub_face)
    rot[at] = pose.rotations
    face[at] = sub_face
