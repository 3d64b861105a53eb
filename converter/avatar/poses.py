"""Named test/demo poses for the avatar, built from the skeleton's rest geometry (world-aligned rests).

Used by the viewer test and scripts/render_avatar_png.py; each is {joint name: local rotation xyzw}.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ..skeleton import Skeleton

FINGERS = ("index", "middle", "ring", "pinky")
CURL_DEGREES = (55.0, 75.0, 55.0)  # proximal, intermediate, distal


def _dir(skel: Skeleton, a: str, b: str) -> np.ndarray:
    _, world = skel.rest_world()
    d = world[skel.index(b)] - world[skel.index(a)]
    return d / np.linalg.norm(d)


def _aim(rest_dir: np.ndarray, target: np.ndarray) -> Rotation:
    rot, _ = Rotation.align_vectors([target / np.linalg.norm(target)], [rest_dir])
    return rot


def curl_axis(skel: Skeleton, side: str) -> np.ndarray:
    """Rest-frame axis about which a positive rotation curls that hand's fingers towards the palm."""
    across = _dir(skel, f"index_01_{side}", f"pinky_01_{side}")
    along = _dir(skel, f"hand_{side}", f"middle_01_{side}")
    palm = np.cross(along, across) if side == "l" else np.cross(across, along)
    axis = np.cross(along, palm)  # curling moves the tip towards the palm
    return axis / np.linalg.norm(axis)


def fist(skel: Skeleton, side: str) -> dict[str, list[float]]:
    """Four fingers curled (the thumb stays)."""
    axis = curl_axis(skel, side)
    return {
        f"{finger}_0{k + 1}_{side}": Rotation.from_rotvec(np.radians(deg) * axis).as_quat().tolist()
        for finger in FINGERS for k, deg in enumerate(CURL_DEGREES)
    }


def raised_forearm(skel: Skeleton, side: str) -> dict[str, list[float]]:
    """Upper arm hanging slightly forward, forearm pointing forward and up in front of the chest."""
    out = -1.0 if side == "r" else 1.0  # the signer's right is -X
    upper = _aim(_dir(skel, f"upperarm_{side}", f"lowerarm_{side}"), np.array([0.2 * out, -1.0, 0.25]))
    fore_world = _aim(_dir(skel, f"lowerarm_{side}", f"hand_{side}"), np.array([-0.35 * out, 0.45, 1.0]))
    return {
        f"upperarm_{side}": upper.as_quat().tolist(),
        f"lowerarm_{side}": (upper.inv() * fore_world).as_quat().tolist(),
    }
