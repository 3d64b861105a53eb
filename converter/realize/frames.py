"""Frames of reference and rotation helpers shared by the realisation steps.

The MMS torso frame (upstream `Bone_Spine2`): +x towards the signer's back, +y up, +z towards the
signer's left. On a world-aligned rig a joint's rest frame is the world, so the MMS axes of a joint
with world rotation W are `W * AXES`, AXES mapping MMS (x, y, z) onto world (-Z, +Y, +X).
Euler triples (x, y, z) are `R = Ry(y) Rx(x) Rz(z)` = `Rotation.from_euler("zxy", [z, x, y])`.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ..ik import swing_q  # noqa: F401  (the realisation steps take it from here)
from ..quat import quat_mul

# Columns: where the MMS x (back), y (up), z (left) axes point in the world at rest.
AXES_MATRIX = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])
AXES = Rotation.from_matrix(AXES_MATRIX)
AXES_Q = AXES.as_quat()
CM = 0.01


def mms_euler(x: float, y: float, z: float) -> Rotation:
    """An MMS Euler triple (radians) as a rotation in MMS axes."""
    return Rotation.from_euler("zxy", [z, x, y])


def mms_frame(world_q: np.ndarray) -> Rotation:
    """MMS axes (T,) of joints with world rotations (T, 4): local MMS vectors -> world."""
    return Rotation.from_quat(world_q) * AXES


def world_delta(frame: Rotation, delta: Rotation) -> Rotation:
    """A rotation given in a (per-frame) frame's axes, expressed as a world rotation."""
    return frame * delta * frame.inv()


def power(rot: Rotation, fraction: float | np.ndarray) -> Rotation:
    """rot ** fraction (the same axis, a fraction of the angle)."""
    f = np.asarray(fraction, float)
    rv = rot.as_rotvec()
    return Rotation.from_rotvec(rv * (f[..., None] if f.ndim else f))


def mms_frame_q(world_q: np.ndarray) -> np.ndarray:
    """`mms_frame` as xyzw arrays (the hot paths avoid building Rotation objects)."""
    return quat_mul(world_q, AXES_Q)
