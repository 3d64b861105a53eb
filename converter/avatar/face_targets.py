"""Where the face units are too weak or missing for sign language, the targets made stronger.

Eyes: the eyeballs' part of the eight eyeLook* targets, as exact rotations about each centre.

The face units turn the eyeballs by only about 21 deg to the side, 11 deg up and 17 deg down at
weight 1 (and not as a rotation: the pupil slides over a deforming ball). ARKit's weight 1 is the
eye's extreme, which for a person is some 30-45 deg, and a gaze that follows the hands needs that
range. So each eyeball's vertices in these targets move to where the rotation by EYE_RANGE puts
them; the skin's part (the lids following the eye) stays as the face units have it. At weight w a
vertex is at v + w (R v - v): the pupil turns by atan2(w sin a, 1 - w (1 - cos a)), which
converter/nonmanual/eyes.py inverts.

Brows: brow raises and frowns mark questions and negation, and at video sizes the face units'
5-7 mm barely show; the brow targets are scaled by BROW_GAIN (a raise of about 1 cm, as people make).

Tongue: the face units' tongueOut is empty; here the tongue slides forward over the lower lip,
the tip moving TONGUE_REACH, the root staying in place.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ..face import FACE_INDEX

DEG = np.pi / 180
EYE_RANGE = {"out": 30.0 * DEG, "in": 30.0 * DEG, "up": 20.0 * DEG, "down": 30.0 * DEG}  # rad at weight 1
EYE_GROUPS = {"Left": "helper-l-eye", "Right": "helper-r-eye"}
TONGUE_GROUP = "helper-tongue"
BROW_TARGETS = ("browDownLeft", "browDownRight", "browInnerUp", "browOuterUpLeft", "browOuterUpRight")
BROW_GAIN = 1.6
TONGUE_REACH = np.array([0.0, -0.004, 0.034])  # m, at the tip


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


def stronger_brows(targets: np.ndarray) -> np.ndarray:
    out = np.array(targets, copy=True)
    for name in BROW_TARGETS:
        out[FACE_INDEX[name]] *= BROW_GAIN
    return out


def tongue_out(targets: np.ndarray, positions: np.ndarray, tongue: np.ndarray) -> np.ndarray:
    """`targets` with tongueOut moving the tongue's vertices forward, more towards the tip."""
    out = np.array(targets, copy=True)
    z = positions[tongue, 2]
    t = (z - z.min()) / max(float(np.ptp(z)), 1e-9)
    s = t * t * (3 - 2 * t)  # the root stays, the tip goes the whole way
    out[FACE_INDEX["tongueOut"], tongue] = s[:, None] * TONGUE_REACH
    return out
