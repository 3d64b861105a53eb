"""Left-handed signer: the motion reflected across the sagittal plane (x = 0), sides swapped."""

from __future__ import annotations

import numpy as np

from ..face import mirror_face_columns
from ..motion import Motion
from .rig import Rig


def reflect_quats(q: np.ndarray) -> np.ndarray:
    """Rotations reflected across the plane x = 0: M R M with M = diag(-1, 1, 1) -> (x, -y, -z, w)."""
    out = np.array(q, dtype=float, copy=True)
    out[..., 1:3] *= -1
    return out


def mirror_motion(motion: Motion, rig: Rig) -> Motion:
    """Every joint takes its partner's reflected local rotation (world-aligned, symmetric rests)."""
    partner = rig.mirror_map
    rot = reflect_quats(motion.rotations[:, partner])
    root = motion.root_translation.copy()
    root[:, 0] *= -1
    face = motion.face[:, mirror_face_columns()]
    return motion.with_(rotations=rot, root_translation=root, face=face)


def mirror_points(points: np.ndarray) -> np.ndarray:
    out = np.array(points, dtype=float, copy=True)
    out[..., 0] *= -1
    return out
