"""Synthetic `.pose` files for tests: the avatar posed by known angles, seen from the front, written with
the pose-format library itself (so the files are what that library writes)."""

from __future__ import annotations

import io

import numpy as np
from scipy.spatial.transform import Rotation

from converter.avatar import load_avatar_skeleton
from converter.pose.hand import HandModel

PX_PER_M = 500.0
CENTRE = np.array([250.0, 250.0])
HAND_NAMES = ["WRIST", "THUMB_CMC", "THUMB_MCP", "THUMB_IP", "THUMB_TIP"] + [
    f"{f}_{j}" for f in ("INDEX_FINGER", "MIDDLE_FINGER", "RING_FINGER", "PINKY")
    for j in ("MCP", "PIP", "DIP", "TIP")]
POSE_NAMES = [f"P{i}" for i in range(33)]


def to_pixels(p: np.ndarray) -> np.ndarray:
    """World (..., 3) -> image pixels (..., 3): x right, y down, z towards the camera."""
    return np.stack([CENTRE[0] + p[..., 0] * PX_PER_M, CENTRE[1] - (p[..., 1] - 1.3) * PX_PER_M,
                     p[..., 2] * PX_PER_M], axis=-1)


def known_hand_motion(T: int = 20, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Finger parameters (T, 22) moving smoothly inside their ranges, and hand orientations (T, 3, 3)
    (fingers up, turning a little about the vertical)."""
    model = HandModel.from_skeleton(load_avatar_skeleton(), "right")
    rng = np.random.default_rng(seed)
    a, b = rng.uniform(0.2, 0.8, (2, model.lower.size))
    s = np.linspace(0, 1, T)[:, None]
    params = model.lower + (model.upper - model.lower) * ((1 - s) * a + s * b)
    base = Rotation.from_euler("x", -80, degrees=True)  # hand from pointing down-forward to up
    turn = Rotation.from_euler("y", np.linspace(-20, 20, T)[:, None], degrees=True)
    return params, (turn * base).as_matrix()


def synthetic_pose(T: int = 20, *, hand: bool = True, tracked: bool = True, depth: bool = False,
                   seed: int = 0) -> bytes:
    """A holistic-like `.pose` file (v0.2) of the avatar's right hand doing `known_hand_motion`."""
    from pose_format import Pose
    from pose_format.numpy.pose_body import NumPyPoseBody
    from pose_format.pose_header import PoseHeader, PoseHeaderComponent, PoseHeaderDimensions

    sk = load_avatar_skeleton()
    model = HandModel.from_skeleton(sk, "right")
    _, rest = sk.rest_world()
    params, G = known_hand_motion(T, seed)
    wrist = rest[sk.role_index("rightUpperArm")] + np.array([0.05, -0.05, 0.3])  # hand in front
    hand_pts = to_pixels(model.points(params, G) + wrist)
    body = np.zeros((T, 33, 3))
    conf_body = np.zeros((T, 33))
    for i, role in ((11, "leftUpperArm"), (12, "rightUpperArm"), (13, "leftLowerArm"), (15, "leftHand"),
                    (23, "leftUpperLeg"), (24, "rightUpperLeg")):
        body[:, i] = to_pixels(rest[sk.role_index(role)])
        conf_body[:, i] = 0.99
    elbow = rest[sk.role_index("rightUpperArm")] + np.array([-0.05, -0.2, 0.1])
    body[:, 14], body[:, 16] = to_pixels(elbow), hand_pts[:, 0]
    conf_body[:, 14] = conf_body[:, 16] = 0.9
    if not depth:
        body[..., 2] = 250.0
        hand_pts[..., 2] = 250.0
    comps = [("POSE_LANDMARKS", POSE_NAMES, body, conf_body)]
    if hand:
        conf = np.full((T, 21), 1.0 if tracked else 0.0)
        comps.append(("RIGHT_HAND_LANDMARKS", HAND_NAMES, hand_pts, conf))
        comps.append(("LEFT_HAND_LANDMARKS", HAND_NAMES, np.zeros((T, 21, 3)), np.zeros((T, 21))))
    parts = [PoseHeaderComponent(n, pts, [(0, 1)], [(255, 0, 0)], "XYZC") for n, pts, _, _ in comps]
    header = PoseHeader(0.2, PoseHeaderDimensions(500, 500, 0), parts)
    data = np.concatenate([c[2] for c in comps], axis=1)[:, None].astype(np.float32)
    confidence = np.concatenate([c[3] for c in comps], axis=1)[:, None].astype(np.float32)
    pose = Pose(header, NumPyPoseBody(30.0, data, confidence))
    buf = io.BytesIO()
    pose.write(buf)
    return buf.getvalue()
