"""The eye model: where the eyes sit in the head, and how the ARKit eyeLook* weights turn them.

The default avatar has no eye joints: the eyeLook* morph targets turn its eyeballs. In each target
an eyeball's vertices move to where a rotation about its centre puts them (converter/avatar/
face_targets.py: EYE_RANGE, 30 deg out, in and down, 20 deg up, at weight 1), so with weights w_k
the pupil (the eyeball's front pole, where the eye texture centres the iris) is at
p = z + sum_k w_k (R_k z - z) from the centre, z the rest gaze. The gaze is the direction of p;
one horizontal and one vertical target reach any direction in the range, and the weights that
point p along a wanted direction u solve a 3 x 3 linear system (z + w_h a_h + w_v a_v = s u).
tests/test_nonmanual_eyes.py follows the pupil on assets/avatar/avatar.glb and checks the model.

Eye angles are in the head's rest-aligned frame (the signer faces +Z, left is +X): yaw > 0 looks
to the signer's left, pitch > 0 up. For the left eye, looking left is eyeLookOutLeft and looking
right eyeLookInLeft; for the right eye the other way round.
"""

from __future__ import annotations

import numpy as np

from ..avatar.face_targets import EYE_RANGE, eye_turn
from ..face import FACE_INDEX

POLE = np.array([0.0, 0.0, 1.0])
# Eyeball centres from the head joint, in the head's rest frame (metres), on the default avatar
# (head joint 1.5151 m above the floor); other rigs scale them by their head height.
EYE_OFFSET = {"left": np.array([0.02886, 0.03882, 0.07379]), "right": np.array([-0.02886, 0.03882, 0.07379])}
AVATAR_HEAD_HEIGHT = 1.5151
DIRECTIONS = ("out", "in", "up", "down")


def _side(side: str) -> str:
    return side.capitalize()


def columns(side: str) -> dict[str, int]:
    return {k: FACE_INDEX[f"eyeLook{k.capitalize()}{_side(side)}"] for k in DIRECTIONS}


def _arm(side: str, direction: str) -> np.ndarray:
    """How far a target moves the pupil at weight 1 (unit eyeball): R z - z."""
    return eye_turn(_side(side), direction).apply(POLE) - POLE


def _towards(side: str) -> tuple[str, str]:
    """The targets that look to the signer's left and right with this eye."""
    return ("out", "in") if side == "left" else ("in", "out")


def angle_range(side: str) -> dict[str, float]:
    """The largest yaw to the left and right and pitch up and down (radians) of one eye."""
    lw, rw = _towards(side)
    return {"left": EYE_RANGE[lw], "right": EYE_RANGE[rw], "up": EYE_RANGE["up"], "down": EYE_RANGE["down"]}


def direction(yaw: np.ndarray, pitch: np.ndarray) -> np.ndarray:
    """Unit gaze vectors (..., 3) in the head's rest frame (yaw about +Y, then pitch)."""
    cp = np.cos(pitch)
    return np.stack([np.sin(yaw) * cp, np.sin(pitch), np.cos(yaw) * cp], axis=-1)


def angles(d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(yaw, pitch) of vectors (..., 3) in the head's rest frame: `direction`'s inverse."""
    return np.arctan2(d[..., 0], d[..., 2]), np.arctan2(d[..., 1], np.hypot(d[..., 0], d[..., 2]))


def pupil(side: str, face: np.ndarray) -> np.ndarray:
    """(T, 3) unit gaze of one eye, head frame, from face weights (T, 52): the model forward."""
    c = columns(side)
    p = np.broadcast_to(POLE, (len(face), 3)).copy()
    for k in DIRECTIONS:
        p += face[:, c[k], None] * _arm(side, k)
    return p / np.linalg.norm(p, axis=1, keepdims=True)


def angles_from_weights(side: str, face: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return angles(pupil(side, face))


def weights_from_angles(side: str, yaw: np.ndarray, pitch: np.ndarray) -> dict[int, np.ndarray]:
    """Face column -> weight (0..1) pointing one eye at (yaw, pitch), clipped to the eye's range."""
    c = columns(side)
    lw, rw = _towards(side)
    rng = angle_range(side)
    yaw = np.clip(yaw, -rng["right"], rng["left"])
    pitch = np.clip(pitch, -rng["down"], rng["up"])
    across = np.where((yaw >= 0)[:, None], _arm(side, lw), _arm(side, rw))
    updown = np.where((pitch >= 0)[:, None], _arm(side, "up"), _arm(side, "down"))
    m = np.stack([across, updown, -direction(yaw, pitch)], axis=-1)  # (T, 3, 3)
    w = np.linalg.solve(m, np.broadcast_to(-POLE, (len(yaw), 3))[..., None])[..., 0]
    h, v = np.clip(w[:, 0], 0.0, 1.0), np.clip(w[:, 1], 0.0, 1.0)
    zero = np.zeros_like(h)
    return {
        c[lw]: np.where(yaw >= 0, h, zero), c[rw]: np.where(yaw < 0, h, zero),
        c["up"]: np.where(pitch >= 0, v, zero), c["down"]: np.where(pitch < 0, v, zero),
    }
