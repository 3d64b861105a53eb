"""MakeHuman `.target` files: sparse per-vertex offsets (`index dx dy dz` lines, OBJ units)."""

from __future__ import annotations

import numpy as np


def read_target(text: str, vertex_count: int, name: str = "target") -> tuple[np.ndarray, np.ndarray]:
    """Vertex indices (K,) strictly increasing and their offsets (K, 3), zero offsets dropped."""
    rows = [line.split() for line in text.splitlines() if line.strip() and not line.lstrip().startswith("#")]
    bad = [i for i, r in enumerate(rows) if len(r) != 4]
    if bad:
        raise ValueError(f"{name}: data line {bad[0] + 1} needs 4 fields (vertex dx dy dz)")
    try:
        index = np.array([int(r[0]) for r in rows], dtype=np.int64)
        delta = np.array([[float(x) for x in r[1:]] for r in rows], dtype=np.float64).reshape(-1, 3)
    except ValueError as exc:
        raise ValueError(f"{name}: {exc}") from None
    if index.size and (index.min() < 0 or index.max() >= vertex_count):
        raise ValueError(f"{name}: vertex index out of range 0..{vertex_count - 1}")
    # Later lines win, as MakeHuman applies them in order.
    dense = np.zeros((vertex_count, 3))
    dense[index] = delta
    keep = np.flatnonzero(np.any(dense != 0.0, axis=1))
    return keep, dense[keep]
