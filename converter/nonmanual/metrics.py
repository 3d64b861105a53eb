"""How well a realised motion does what its non-manual spans ask (the tests and bench/bench_nonmanual.py
measure with these): the eyes' error against the hand they follow, the head's turn against a
reference realisation and its spectrum, how far the feet moved."""

from __future__ import annotations

import numpy as np

from ..motion import Motion
from ..quat import quat_inv, quat_log, quat_mul, quat_rotate
from ..realize.pose import Pose
from ..realize.rig import Rig
from . import eyes as model
from .gaze import Eyes, palm
from .spans import Span


def span_frames(span: Span, motion: Motion) -> np.ndarray:
    """Output frames from the span's first row's start to its last row's end."""
    t = motion.times
    return np.flatnonzero((t >= span.start - 1e-9) & (t <= span.end + 1e-9))


def gaze_error(motion: Motion, span: Span, mirrored: bool = False) -> np.ndarray:
    """Degrees, per frame of a `domhand`/`ndomhand` span, between each eye's gaze (the eye model on
    the motion's eyeLook* weights, in its head) and the direction from that eye to the palm: the
    worse of the two eyes. After mirroring the dominant hand is the left one."""
    rig = Rig(motion.skeleton)
    pose = Pose(motion.skeleton, motion.rotations, motion.root_translation)
    eyes = Eyes(rig)
    k = span_frames(span, motion)
    side = span.value[0][:-4]
    if mirrored:
        side = "ndom" if side == "dom" else "dom"
    target = palm(pose, rig, side)[k]
    head = pose.world_quat(eyes.head)[k]
    worst = np.zeros(len(k))
    for eye in ("left", "right"):
        d = quat_rotate(head, model.pupil(eye, motion.face[k]))
        to = target - eyes.position(pose, eye)[k]
        to /= np.linalg.norm(to, axis=1, keepdims=True)
        worst = np.maximum(worst, np.degrees(np.arccos(np.clip(np.sum(d * to, axis=1), -1, 1))))
    return worst


def head_turn(motion: Motion, reference: Motion) -> np.ndarray:
    """(T, 3) rotation vectors of the head against the same frames of `reference`, in the head's own
    rest-aligned frame (y: its up axis, a shake; x: its left axis, a nod, chin down > 0)."""
    h = motion.skeleton.role_index("head")
    qa, _ = motion.world()
    qb, _ = reference.world()
    return quat_log(quat_mul(quat_inv(qb[:, h]), qa[:, h]))


def spectrum_peak(x: np.ndarray, fps: float) -> float:
    """Frequency (Hz) of the largest peak of a signal's spectrum (Hann window, 16x zero padding)."""
    n = 16 * len(x)
    f = np.fft.rfftfreq(n, 1 / fps)
    return float(f[np.argmax(np.abs(np.fft.rfft((x - x.mean()) * np.hanning(len(x)), n)))])


def feet_drift(motion: Motion, reference: Motion) -> float:
    """Metres: the farthest any foot or toe joint is from where it is in `reference`."""
    sk = motion.skeleton
    feet = [sk.role_index(r) for r in ("leftFoot", "rightFoot", "leftToes", "rightToes") if sk.has_role(r)]
    _, p = motion.world()
    _, p0 = reference.world()
    return float(np.linalg.norm(p[:, feet] - p0[:, feet], axis=2).max())
