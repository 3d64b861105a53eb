"""Retiming: a clip resampled onto the output frames of a row (rotations by slerp, the rest linearly)."""

from __future__ import annotations

import numpy as np

from ..motion import Motion
from ..quat import CHUNK, slerp


def clip_times(frame_times: np.ndarray, start: np.ndarray | float, end: np.ndarray | float,
               frames: np.ndarray | int) -> np.ndarray:
    """Clip-frame coordinates (fractional) of output times: a clip of `frames` frames with its first
    frame at `start` and its last at `end` (both ends included, as upstream's linear resampling).
    Every argument broadcasts, so one call serves many rows."""
    span = np.asarray(end, float) - start
    u = np.where(span > 0, np.clip((frame_times - start) / np.where(span > 0, span, 1.0), 0.0, 1.0), 0.0)
    return u * (np.asarray(frames) - 1)


def sample_many(clips: list[Motion], which: np.ndarray, positions: np.ndarray):
    """Output frame i samples clip `which[i]` at fractional frame `positions[i]`: rotations by slerp
    (only of joints some clip moves), the rest linearly. Returns rotations (N, J, 4), root translation
    (N, 3), face (N, 52)."""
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
