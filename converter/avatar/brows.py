"""Eyebrows painted on the skin: how much brow each vertex shows (the GLB writer turns it into
vertex colours, COLOR_0, which glTF multiplies with the base colour).

The MakeHuman base mesh is bald and browless: a brow raise or frown then shows only as faint
shading, and in sign language the brows carry grammar (yes/no questions, wh-questions, negation).
A dark band over each brow ridge, on the vertices the brow targets move, makes their movement
read at video sizes. The band follows an arc above each eye (in the front view: from the inner
corner, up over the eye, down to the tail), thicker inside than at the tail, fading at its edges.
"""

from __future__ import annotations

import numpy as np

# Left brow in the front view, relative to the left eyeball's centre (metres): x from the inner end
# to the tail, the centre line's height at the inner end, the middle and the tail, half-thickness
# at the inner end and the tail.
X_RANGE = (-0.018, 0.027)
HEIGHTS = (0.0165, 0.0215, 0.0170)
HALF = (0.0052, 0.0032)
SMOOTHING = 2


def brow_alpha(positions: np.ndarray, normals: np.ndarray, triangles: np.ndarray,
               eye_centres: dict[str, np.ndarray]) -> np.ndarray:
    """(V,) 0..1: how much of the brows' colour each skin vertex takes. The band is smoothed over
    the mesh (SMOOTHING passes of neighbour averaging, then the edge sharpened again), so that
    single vertices inside it do not show as dark spikes across their triangles."""
    alpha = np.zeros(len(positions))
    for side, centre in eye_centres.items():
        sign = 1.0 if side == "Left" else -1.0  # the right brow is the left one mirrored
        rel = positions - centre
        u = (rel[:, 0] * sign - X_RANGE[0]) / (X_RANGE[1] - X_RANGE[0])  # 0 at the inner end, 1 at the tail
        inner, mid, tail = HEIGHTS
        # a parabola through the three heights (at u = 0, 0.5, 1)
        line = inner * (1 - u) * (1 - 2 * u) + mid * 4 * u * (1 - u) + tail * u * (2 * u - 1)
        half = HALF[0] + (HALF[1] - HALF[0]) * np.clip(u, 0, 1)
        # full inside, fading over the outer 40 % of the half-thickness and the last 15 % of the length
        across = np.clip(2.5 * (1 - np.abs(rel[:, 1] - line) / half), 0, 1)
        along = np.clip(np.minimum(u / 0.1, (1 - u) / 0.15), 0, 1)
        front = (normals[:, 2] > 0.25) & (rel[:, 2] > -0.005)
        alpha = np.maximum(alpha, np.where(front, across * along, 0.0))
    return _smoothed(alpha, positions, triangles)


def _smoothed(alpha: np.ndarray, positions: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    # vertices that share a position (split at UV seams) share a value
    _, same = np.unique(np.round(positions, 7), axis=0, return_inverse=True)
    same = same.ravel()
    n = same.max() + 1
    a = np.zeros(n)
    np.maximum.at(a, same, alpha)
    t = same[triangles]
    edges = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    edges = np.concatenate([edges, edges[:, ::-1]])
    degree = np.bincount(edges[:, 0], minlength=n) + 1.0
    for _ in range(SMOOTHING):
        a = (a + np.bincount(edges[:, 0], weights=a[edges[:, 1]], minlength=n)) / degree
    a = np.clip((a - 0.06) / 0.3, 0.0, 1.0)
    return (a * a * (3 - 2 * a))[same]
