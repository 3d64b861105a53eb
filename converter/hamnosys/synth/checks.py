"""Plausibility beyond converter/dictionary/demo/checks.py for synthesised clips: no hand point inside
the head (an ellipsoid inside the avatar's head, measured on its mesh; see body.BodyModel)."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ...dictionary.demo.checks import hand_points
from ...dictionary.demo.compile import TORSO_BASIS
from ...motion import Motion
from .body import BodyModel


def body_problems(motion: Motion, body: BodyModel) -> list[str]:
    """Readable problems (empty: none): frames where a hand joint is inside the head."""
    sk = motion.skeleton
    wq, pos = motion.world()
    head = sk.role_index("head")
    centre, axes = body.head_ellipsoid
    # The ellipsoid is measured at rest in the torso frame; it moves with the head joint.
    rest_q, rest_p = sk.rest_world()
    basis = Rotation.from_matrix(TORSO_BASIS)
    origin = rest_p[sk.role_index("upperChest")]
    centre_world_rest = origin + basis.apply(centre)
    offset = centre_world_rest - rest_p[head]
    rot = Rotation.from_quat(wq[:, head])
    c = pos[:, head] + rot.apply(offset)  # (T, 3)
    pts = pos[:, hand_points(motion)] - c[:, None]
    rel = basis.inv().apply(pts.reshape(-1, 3)).reshape(pts.shape)
    inside = np.sum((rel / axes) ** 2, axis=-1) < 1.0
    if inside.any():
        frames = np.flatnonzero(inside.any(axis=1))
        return [f"a hand is inside the head in {len(frames)} frames (first {frames[0]})"]
    return []
