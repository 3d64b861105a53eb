"""Retiming: a clip resampled onto the output frames of a row (rotations by slerp, the rest linearly)."""

from __future__ import annotations

import numpy as np

from ..motion import Motion
from .frames import CHUNK, slerp


def clip_times(frame_times: np.ndarray, start: float, end: float, clip: Motion) -> np.ndarray:
    """Clip-frame coordinates (fractional) of output times: the clip's first frame at `start`, its
    last at `end` (both ends included, as upstream's linear resampling)."""
    span = end - start
    u = np.clip((frame_times - start) / span, 0.0, 1.0) if span > 0 else np.zeros_like(frame_times)
    return u * (clip.frames - 1)


def resample(clip: Motion, positions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rotations (n, J, 4), root translation (n, 3), face (n, 52) at fractional clip frames."""
    F = clip.frames
    pos = np.clip(np.asarray(positions, float), 0.0, F - 1)
    i0 = np.minimum(np.floor(pos).astype(np.int64), max(F - 2, 0))
    i1 = np.minimum(i0 + 1, F - 1)
    w = pos - i0
    if F == 1:
        w = np.zeros_like(w)
    # Joints the clip never moves need no interpolation (most of a body, in most signs).
    moving = np.flatnonzero(np.any(clip.rotations != clip.rotations[:1], axis=(0, 2)))
    rot = np.empty((len(pos),) + clip.rotations.shape[1:])
    rot[:] = clip.rotations[0]
    if len(moving):
        q0, q1 = clip.rotations[i0][:, moving], clip.rotations[i1][:, moving]
        rot[:, moving] = slerp(q0, q1, np.broadcast_to(w[:, None], q0.shape[:2]))
    lin = w[:, None]
    root = clip.root_translation[i0] * (1 - lin) + clip.root_translation[i1] * lin
    face = clip.face[i0] * (1 - lin) + clip.face[i1] * lin
    return rot, root, face


def sample_many(clips: list[Motion], which: np.ndarray, positions: np.ndarray):
    """`resample` for many rows at once: output frame i samples clip `which[i]` at fractional frame
    `positions[i]`. Returns rotations (N, J, 4), root translation (N, 3), face (N, 52)."""
    frames = np.array([c.frames for c in clips])
    offsets = np.concatenate([[0], np.cumsum(frames)[:-1]])
    F = frames[which]
    pos = np.clip(np.asarray(positions, float), 0.0, F - 1)
    i0 = np.minimum(np.floor(pos).astype(np.int64), np.maximum(F - 2, 0))
    i1 = np.minimum(i0 + 1, F - 1)
    w = np.where(F > 1, pos - i0, 0.0)
    g0, g1 = offsets[which] + i0, offsets[which] + i1
    stacked = np.concatenate([c.rotations for c in clips])
    moving = np.zeros(stacked.shape[1], dtype=bool)
    for c in clips:  # joints some clip moves; the others are copied
        moving |= np.any(c.rotations != c.rotations[:1], axis=(0, 2))
    live = np.flatnonzero(moving)
    rot = stacked[g0]
    block = max(1, CHUNK // max(len(live), 1))  # frames per block: the arrays stay in cache
    for s in range(0, len(w) if len(live) else 0, block):
        sl = slice(s, s + block)
        q1 = stacked[g1[sl]][:, live]
        rot[sl, live] = slerp(rot[sl][:, live], q1, np.broadcast_to(w[sl, None], q1.shape[:2]))
    lin = w[:, None]
    roots = np.concatenate([c.root_translation for c in clips])
    faces = np.concatenate([c.face for c in clips])
    root = roots[g0] * (1 - lin) + roots[g1] * lin
    face = faces[g0] * (1 - lin) + faces[g1] * lin
    return rot, root, face
