"""How faithfully a clip follows its recording: measured from the `.pose` landmarks and the clip's
own joints (forward kinematics of the avatar), with nothing from the solver.

- `hand_error`: the avatar's 16 hand joints (wrist, thumb CMC/MCP/IP, MCP/PIP/DIP of four fingers)
  projected on the front view, aligned to the same 16 landmarks by the best 2D similarity (rotation,
  uniform scale, translation; no reflection), mean point distance / hand size (landmark wrist to
  middle MCP), per frame.
- `direction_error`: angle between the 2D directions of each finger segment (MCP-PIP, PIP-DIP and
  DIP-tip; the avatar's distal bone for the last) after that alignment's rotation, on segments that
  are not foreshortened: at least 70 % of their usual 2D length (the 90th percentile of that
  segment's length over all the recordings given, in hand sizes) and at least 0.12 hand sizes.
- `wrist_error`: the wrist relative to the shoulder midpoint, in shoulder widths, avatar vs
  landmarks (front view), per frame.

Clip frame for recording frame k: the one nearest time k / recording fps.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..motion import Motion
from ..quat import quat_rotate
from . import landmarks as lm
from .format import PoseFile

# MediaPipe hand point -> avatar role suffix, for the 16 points the avatar has a joint at.
JOINT_POINTS = {
    0: "Hand", 1: "ThumbMetacarpal", 2: "ThumbProximal", 3: "ThumbDistal",
    5: "IndexProximal", 6: "IndexIntermediate", 7: "IndexDistal",
    9: "MiddleProximal", 10: "MiddleIntermediate", 11: "MiddleDistal",
    13: "RingProximal", 14: "RingIntermediate", 15: "RingDistal",
    17: "LittleProximal", 18: "LittleIntermediate", 19: "LittleDistal",
}
# Finger segments (from point, to point): the thumb's three, three per finger; each ends at the tip.
SEGMENTS = [(1, 2), (2, 3), (3, 4)] + [(b + k, b + k + 1) for b in (5, 9, 13, 17) for k in range(3)]
NOT_FORESHORTENED = 0.7
MIN_SEGMENT = 0.12


@dataclass(frozen=True)
class ClipFidelity:
    hand_error: np.ndarray  # (T,) mean joint error / hand size, per recording frame
    direction_error: np.ndarray  # (K,) degrees, every not-foreshortened segment of every frame
    wrist_error: np.ndarray  # (T,) shoulder widths


def _similarity(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Best 2D similarity (no reflection) taking points a (T, N, 2) onto b: rotation (T, 2, 2),
    scale (T,), translation (T, 2); b ~ s * a @ R.T + t (Umeyama)."""
    ma, mb = a.mean(1, keepdims=True), b.mean(1, keepdims=True)
    A, B = a - ma, b - mb
    H = np.einsum("tni,tnj->tij", B, A)  # sum b a^T
    U, S, Vt = np.linalg.svd(H)
    d = np.sign(np.linalg.det(U @ Vt))
    D = np.stack([np.ones_like(d), d], axis=-1)
    R = U @ (D[..., None] * Vt)
    s = (S * D).sum(-1) / np.maximum((A ** 2).sum(axis=(1, 2)), 1e-12)
    t = mb[:, 0] - s[:, None] * np.einsum("tij,tj->ti", R, ma[:, 0])
    return R, s, t


def _front(p: np.ndarray) -> np.ndarray:
    """World (..., 3) -> front-view image axes (x right = +X, y down = -Y)."""
    return p[..., :2] * np.array([1.0, -1.0])


def _frames_for(motion: Motion, pose: PoseFile) -> np.ndarray:
    k = np.arange(pose.frames)
    return np.clip(np.round(k / pose.fps * motion.fps).astype(int), 0, motion.frames - 1)


def _avatar_points(motion: Motion, side: str, frames: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Avatar hand joint positions (T, 21, 3) in MediaPipe order (tips: the distal bone's end, the
    distal joint's rest offset from its parent carried on by its world rotation) and the wrist."""
    sk = motion.skeleton
    wq, wp = motion.world()
    wq, wp = wq[frames], wp[frames]
    out = np.zeros((len(frames), 21, 3))
    for i, role in JOINT_POINTS.items():
        out[:, i] = wp[:, sk.role_index(side + role)]
    for tip, role in ((4, "ThumbDistal"), (8, "IndexDistal"), (12, "MiddleDistal"), (16, "RingDistal"),
                      (20, "LittleDistal")):
        j = sk.role_index(side + role)
        out[:, tip] = wp[:, j] + quat_rotate(wq[:, j], np.broadcast_to(sk.offsets[j], (len(frames), 3)))
    return out, wp


def _hand_landmarks(pose: PoseFile, side: str) -> tuple[np.ndarray, np.ndarray]:
    comp = pose.component(lm.HANDS[side])
    if comp is None:
        raise ValueError(f"{pose.path}: no {lm.HANDS[side]}")
    return comp.data[..., :2], (comp.confidence > 0).sum(1) >= 15


def segment_reference(poses: Sequence[PoseFile], side: str = "right") -> np.ndarray:
    """Usual 2D length of each segment (hand sizes): 90th percentile over all tracked frames."""
    lengths = []
    for pose in poses:
        h, ok = _hand_landmarks(pose, side)
        size = np.linalg.norm(h[ok, 9] - h[ok, 0], axis=-1)[:, None]
        seg = [np.linalg.norm(h[ok, b] - h[ok, a], axis=-1) for a, b in SEGMENTS]
        lengths.append(np.stack(seg, 1) / size)
    return np.quantile(np.concatenate(lengths), 0.9, axis=0)


def clip_fidelity(motion: Motion, pose: PoseFile, reference: np.ndarray, side: str = "right") -> ClipFidelity:
    """The three measures of one clip against its recording (tracked frames only)."""
    h, ok = _hand_landmarks(pose, side)
    frames = _frames_for(motion, pose)[ok]
    h = h[ok]
    pts, wp = _avatar_points(motion, side, frames)
    a2, b2 = _front(pts), h
    joints = list(JOINT_POINTS)
    R, s, t = _similarity(a2[:, joints], b2[:, joints])
    aligned = s[:, None, None] * np.einsum("tij,tnj->tni", R, a2) + t[:, None]
    size = np.linalg.norm(b2[:, 9] - b2[:, 0], axis=-1)
    hand = np.linalg.norm(aligned[:, joints] - b2[:, joints], axis=-1).mean(1) / size
    dirs = []
    for k, (a, b) in enumerate(SEGMENTS):
        va, vb = aligned[:, b] - aligned[:, a], b2[:, b] - b2[:, a]
        lb = np.linalg.norm(vb, axis=-1) / size
        use = (lb >= NOT_FORESHORTENED * reference[k]) & (lb >= MIN_SEGMENT)
        ang = np.degrees(np.abs(np.arctan2(va[:, 0] * vb[:, 1] - va[:, 1] * vb[:, 0], np.sum(va * vb, -1))))
        dirs.append(ang[use])
    body = pose.component(lm.POSE)
    sh = body.data[ok][:, [lm.SHOULDER["left"], lm.SHOULDER["right"]], :2]
    mid, width = sh.mean(1), np.linalg.norm(sh[:, 0] - sh[:, 1], axis=-1)
    want = (h[:, 0] - mid) / width[:, None]
    sk = motion.skeleton
    ua = _front(wp[:, [sk.role_index("leftUpperArm"), sk.role_index("rightUpperArm")]])
    amid, awidth = ua.mean(1), np.linalg.norm(ua[:, 0] - ua[:, 1], axis=-1)
    got = (_front(pts[:, 0]) - amid) / awidth[:, None]
    return ClipFidelity(hand, np.concatenate(dirs), np.linalg.norm(got - want, axis=-1))


def finger_angular_speed(motion: Motion, side: str = "right") -> np.ndarray:
    """Per frame step and finger joint (T-1, 15), rad/s of the joint's local rotation."""
    from ..roles import finger_roles

    sk = motion.skeleton
    idx = [sk.role_index(r) for r in finger_roles(side) if sk.has_role(r)]
    q = motion.rotations[:, idx]
    dot = np.abs(np.sum(q[1:] * q[:-1], axis=-1))
    return 2 * np.arccos(np.clip(dot, 0.0, 1.0)) * motion.fps


def handshape(motion: Motion, side: str = "right") -> np.ndarray:
    """The handshape of a clip: local rotations (15, 4) of the finger joints at its middle frame."""
    from ..roles import finger_roles

    sk = motion.skeleton
    idx = [sk.role_index(r) for r in finger_roles(side) if sk.has_role(r)]
    return motion.rotations[motion.frames // 2, idx]


def handshape_distance(a: np.ndarray, b: np.ndarray) -> float:
    """RMS over the finger joints of the angle (degrees) between two handshapes."""
    dot = np.abs(np.sum(a * b, axis=-1))
    ang = 2 * np.arccos(np.clip(dot, 0.0, 1.0))
    return float(np.degrees(np.sqrt(np.mean(ang ** 2))))
