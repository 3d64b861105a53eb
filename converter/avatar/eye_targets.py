"""The eyeballs' part of the eight eyeLook* targets, as exact rotations about each eyeball's centre.

The face units turn the eyeballs by only about 21 deg to the side, 11 deg up and 17 deg down at
weight 1 (and not as a rotation: the pupil slides over a deforming ball). ARKit's weight 1 is the
eye's extreme, which for a person is some 30-45 deg, and a gaze that follows the hands needs that
range. So each eyeball's vertices in these targets move to where the rotation by EYE_RANGE puts
them; the skin's part (the lids following the eye) stays as the face units have it. At weight w a
vertex is at v + w (R v - v): the pupil turns by atan2(w sin a, 1 - w (1 - cos a)), which
converter/nonmanual/eyes.py inverts.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ..face import FACE_INDEX

DEG = np.pi / 180
EYE_RANGE = {"out": 30.0 * DEG, "in": 30.0 * DEG, "up": 20.0 * DEG, "down": 30.0 * DEG}  # rad at weight 1
EYE_GROUPS = {"Left": "helper-l-eye", "Right": "helper-r-eye"}


def eye_turn(side: str, direction: str) -> Rotation:
    """The rotation of one eyeball (world-aligned axes; the signer's left is +X, up +Y, front +Z)."""
    a = EYE_RANGE[direction]
    if direction in ("up", "down"):
        return Rotation.from_rotvec([-a if direction == "up" else a, 0.0, 0.0])  # up: front towards +Y
    towards_left = (direction == "out") == (side == "Left")  # the left eye looks out to +X
    return Rotation.from_rotvec([0.0, a if towards_left else -a, 0.0])


def rotational_eye_targets(targets: np.ndarray, positions: np.ndarray,
                           eye_vertices: dict[str, np.ndarray]) -> np.ndarray:
    """`targets` (52, N, 3) with the eyeballs' deltas of the eyeLook* targets replaced; `eye_vertices`
    maps "Left"/"Right" to each eyeball's vertex indices."""
    out = np.array(targets, copy=True)
    for side, idx in eye_vertices.items():
        centre = positions[idx].mean(axis=0)
        arm = positions[idx] - centre
        for direction in ("out", "in", "up", "down"):
            k = FACE_INDEX[f"eyeLook{direction.capitalize()}{side}"]
            for other in eye_vertices.values():  # a target of one eye leaves the other one alone
                out[k, other] = 0.0
            out[k, idx] = eye_turn(side, direction).apply(arm) - arm
    return out
