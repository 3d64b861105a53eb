"""Where the parts of a hand are, for a handshape: HamNoSys hand sites in the hand's own frame.

The hand is posed with the project's finger model (converter/dictionary/demo/hand.py) and put through
forward kinematics once per handshape (cached). Coordinates are in the hand frame (f = wrist to the
middle knuckle, n = out of the palm, f x n), metres from the wrist: a hand orientation matrix
(compile.orientation_matrix) maps them into the torso frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from ...dictionary.demo.compile import Rig
from ...dictionary.demo.hand import finger_rotations, shape_params
from ...dictionary.demo.handshapes import FINGERS, Handshape
from ..model import HandSite

PALM_DEPTH = 0.015  # palm and back surface from the plane of the bones
FINGER_DEPTH = 0.007  # finger pad / nail from the finger's bones
TIP_FRACTION = 0.85  # fingertip beyond the last joint, as a fraction of the middle phalanx
FINGER_INDEX = {1: "Thumb", 2: "Index", 3: "Middle", 4: "Ring", 5: "Little"}


@dataclass(frozen=True)
class HandPoints:
    """Named points of one posed hand (hand frame, metres) and a cloud of surface points."""

    named: dict[str, np.ndarray]
    cloud: np.ndarray  # (N, 3)

    def site(self, s: HandSite | None) -> np.ndarray | None:
        """A HamNoSys hand site; None for the hand as a whole (the caller picks the nearest point)."""
        if s is None or (s.part is None and not s.fingers):
            return None
        fingers = s.fingers or ((2, 3, 4, 5) if s.part and s.part.startswith("finger") else ())
        if s.part is None or not s.part.startswith("finger"):
            if s.part is None:  # fingers named alone: their tips
                p = np.mean([self.named[f"{FINGER_INDEX[f]}.fingertip"] for f in fingers], axis=0)
            else:
                p = self.named[s.part]
        else:
            key = s.part if s.face is None else f"{s.part}.{s.face}"
            pts = [
                self.named.get(f"{FINGER_INDEX[f]}.{key}", self.named[f"{FINGER_INDEX[f]}.{s.part}"])
                for f in fingers
            ]
            p = np.mean(pts, axis=0)
        if s.between is not None:
            q = self.site(s.between)
            if q is not None:
                p = (p + q) / 2
        return p

    def normal(self, s: HandSite | None) -> np.ndarray:
        """Outward direction of a hand site (hand frame), for placing another hand against it."""
        part = (s.face or s.part) if s is not None else None
        n = {
            "palm": (0, 1, 0),
            "handback": (0, -1, 0),
            "thumbside": (0, 0, 1),
            "pinkyside": (0, 0, -1),
            "wristback": (0, -1, 0),
            "wristpulse": (0, 1, 0),
            "thumbball": (0, 1, 0),
            "fingertip": (1, 0, 0),
            "fingerpad": (0, 1, 0),
            "fingernail": (0, -1, 0),
            "fingermidjoint": (0, -1, 0),
            "fingerbase": (0, -1, 0),
            "fingerside": (0, 0, 1),
        }.get(part or "palm", (0, 1, 0))
        return np.array(n, float)


def hand_points(rig: Rig, side: str, shape: Handshape) -> HandPoints:
    """The hand sites of `shape` on `rig`'s `side` hand ("right" | "left")."""
    key = (side, shape)
    cache = rig.__dict__.setdefault("_hamnosys_hand_points", {})
    if key in cache:
        return cache[key]
    sk = rig.skeleton
    geo = rig.hands[side]
    rot = sk.rest_pose(1)
    for role, q in finger_rotations(geo, shape_params(shape)[None]).items():
        rot[:, sk.role_index(role)] = q
    wq, wp = sk.fk(rot)
    wq, wp = wq[0], wp[0]
    wrist = wp[sk.role_index(side + "Hand")]
    to_hand = geo.frame.T  # world-rest offsets -> (f, n, f x n) coordinates

    def at(role: str) -> np.ndarray:
        return to_hand @ (wp[sk.role_index(side + role)] - wrist)

    def turned(role: str, v: np.ndarray) -> np.ndarray:
        return to_hand @ Rotation.from_quat(wq[sk.role_index(side + role)]).apply(v)

    n_world, r_world = geo.n, geo.r
    named: dict[str, np.ndarray] = {}
    cloud = [np.zeros(3)]
    for finger in ("Thumb", *FINGERS):
        parts = (
            ("Metacarpal", "Proximal", "Distal")
            if finger == "Thumb"
            else ("Proximal", "Intermediate", "Distal")
        )
        base, mid, last = (at(finger + p) for p in parts)
        tip = last + TIP_FRACTION * (last - mid)
        pad_dir = turned(finger + parts[2], n_world)
        side_dir = turned(finger + parts[0], r_world)
        pad = last + 0.5 * (tip - last) + FINGER_DEPTH * pad_dir
        named.update(
            {
                f"{finger}.fingertip": tip,
                f"{finger}.fingerpad": pad,
                f"{finger}.fingernail": pad - 2 * FINGER_DEPTH * pad_dir,
                f"{finger}.fingermidjoint": mid,
                f"{finger}.fingermidjoint.handback": mid - FINGER_DEPTH * pad_dir,
                f"{finger}.fingermidjoint.palm": mid + FINGER_DEPTH * pad_dir,
                f"{finger}.fingerbase": base,
                f"{finger}.fingerside": (mid + last) / 2 + 0.009 * side_dir,
            }
        )
        cloud += [
            base,
            mid,
            last,
            tip,
            pad,
            pad - 2 * FINGER_DEPTH * pad_dir,
            (base + mid) / 2,
            (mid + last) / 2,
        ]
    knuckles = np.array([at(f + "Proximal") for f in FINGERS])
    centre = (knuckles.mean(axis=0) + np.zeros(3)) / 2
    n = np.array([0.0, 1.0, 0.0])  # hand frame: out of the palm
    r = to_hand @ r_world
    named.update(
        {
            "palm": centre + PALM_DEPTH * n,
            "handback": centre - PALM_DEPTH * n,
            "thumbside": knuckles[0] * 0.7 + 0.01 * r,
            "pinkyside": (knuckles[3] + np.zeros(3)) / 2 - 0.012 * r,
            "wristback": -0.02 * n,
            "wristpulse": 0.02 * n,
            "thumbball": (at("ThumbMetacarpal") + centre) / 2 + 0.012 * n,
        }
    )
    for k in knuckles:
        cloud += [k + PALM_DEPTH * n * 0.7, k - PALM_DEPTH * n * 0.7]
    cloud += [named[k] for k in ("palm", "handback", "thumbside", "pinkyside", "wristback", "wristpulse")]
    out = HandPoints(named, np.array(cloud))
    cache[key] = out
    return out
