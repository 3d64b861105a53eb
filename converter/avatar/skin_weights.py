"""MPFB weight files (`{"weights": {bone: [[vertex, weight], ...]}}`) to glTF's 4 influences."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np


def dense_weights(
    weights: Mapping[str, Sequence], joint_names: Sequence[str], vertex_count: int
) -> np.ndarray:
    """(V, J) weight matrix; bones the skeleton lacks are an error (they would silently vanish)."""
    unknown = sorted(set(weights) - set(joint_names))
    if unknown:
        raise ValueError(f"weights name bones the skeleton lacks: {unknown[:5]}")
    w = np.zeros((vertex_count, len(joint_names)))
    for j, name in enumerate(joint_names):
        pairs = np.asarray(weights.get(name, []), dtype=np.float64).reshape(-1, 2)
        w[pairs[:, 0].astype(np.int64), j] += pairs[:, 1]
    return w


def top_influences(dense: np.ndarray, k: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """The k largest weights per vertex, renormalised: joints (V, k) uint16, weights (V, k) float32.

    Unused slots get joint 0 and weight 0 (glTF requires unused slots to be zero and the validator
    rejects a repeated joint with non-zero weight). Ties break towards the lower joint index so the
    result is reproducible. Every vertex must have some weight.
    """
    order = np.argsort(-dense, axis=1, kind="stable")[:, :k]
    top = np.take_along_axis(dense, order, axis=1)
    total = top.sum(axis=1)
    if np.any(total <= 0):
        raise ValueError(f"{int(np.sum(total <= 0))} vertices have no skin weight")
    top = top / total[:, None]
    joints = np.where(top > 0, order, 0).astype(np.uint16)
    w32 = top.astype(np.float32)
    # Put float32 rounding error on the largest weight so each row sums to 1 as closely as float32 can.
    w32[:, 0] += np.float32(1.0) - w32.sum(axis=1, dtype=np.float32)
    return joints, w32


def surface_weights(
    dense: np.ndarray, triangles: np.ndarray, picked: np.ndarray, bary: np.ndarray
) -> np.ndarray:
    """(Q, J) weights at surface points: the barycentric blend of their triangle's vertex weights.

    `picked` (Q,) indexes `triangles`, `bary` (Q, 3) are the points' coordinates in them (as
    converter/avatar/geometry.py `closest_points` gives). Used to bind clothing to the body under it:
    a garment vertex that takes the weights of the skin point beneath it moves as that skin does.
    """
    corners = np.asarray(triangles)[picked]  # (Q, 3) vertex indices
    return np.einsum("qc,qcj->qj", bary, dense[corners])
