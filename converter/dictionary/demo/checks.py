"""Plausibility checks for a dictionary clip: numbers, joint ranges, hands outside the body, rest ends.

`clip_problems(motion, rest)` returns readable problems (empty = fine). The demo build runs it on
every clip and the tests run it on the committed dictionary.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ...motion import Motion
from ...quat import twist_angle
from ...roles import FINGER_SUFFIXES

MIN_DURATION, MAX_DURATION = 0.4, 1.5  # seconds: about as long as a real sign
# Largest rotation (degrees) of a joint away from its rest orientation, by role.
_LIMITS = {
    "hips": 15.0, "spine": 15.0, "chest": 15.0, "upperChest": 15.0, "neck": 30.0, "head": 40.0,
    "Shoulder": 20.0, "UpperArm": 130.0, "LowerArm": 150.0,
    "ThumbMetacarpal": 75.0, "ThumbProximal": 80.0, "ThumbDistal": 80.0,
}
FINGER_LIMIT = 110.0  # long fingers
WRIST_MAX_BEND = 95.0  # degrees of the hand's swing off the forearm line (flexion/extension, deviation)
FOREARM_TWIST = 115.0  # degrees of pronation/supination from the rig's rest, elbow and wrist joints together
ELBOW_MAX_FLEX = 155.0  # degrees between upper arm and forearm directions: never folded through
TORSO_RADIUS = 0.10  # metres: a capsule around the spine, hips to neck
THIGH_RADIUS = 0.075
MAX_WRIST_SPEED = 2.5  # m/s: fast for a signer, but human
REST_TOLERANCE_DEG = 2.0
REST_TOLERANCE_M = 0.003


def _limit(role: str) -> float | None:
    if role in _LIMITS:
        return _LIMITS[role]
    for side in ("left", "right"):
        if role.startswith(side):
            suffix = role[len(side):]
            if suffix in _LIMITS:
                return _LIMITS[suffix]
            if suffix in FINGER_SUFFIXES:
                return FINGER_LIMIT
    return None


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of points p (T, N, 3) from segments a-b (T, 3)."""
    ab = (b - a)[:, None]
    t = np.clip(np.sum((p - a[:, None]) * ab, axis=-1) / np.sum(ab * ab, axis=-1), 0.0, 1.0)
    return np.linalg.norm(p - (a[:, None] + t[..., None] * ab), axis=-1)


def hand_points(motion: Motion) -> list[int]:
    sk = motion.skeleton
    return [sk.index_of[j] for r, j in sk.roles.items()
            if r.endswith("Hand") or any(r.endswith(s) for s in FINGER_SUFFIXES)]


def clip_problems(motion: Motion, rest: Motion | None = None,
                  durations: tuple[float, float] = (MIN_DURATION, MAX_DURATION)) -> list[str]:
    """What is implausible about a clip (empty list: nothing). `rest`: the rest pose clip to match;
    `durations`: the plausible length in seconds (a sign with repetitions takes longer)."""
    sk = motion.skeleton
    out: list[str] = []
    lo, hi = durations
    if not (lo <= motion.duration <= hi):
        out.append(f"duration {motion.duration:.3f} s outside {lo}-{hi} s")
    arrays = {"rotations": motion.rotations, "root": motion.root_translation, "face": motion.face}
    bad = [k for k, a in arrays.items() if not np.all(np.isfinite(a))]
    if bad:
        return out + [f"non-finite numbers in {', '.join(bad)}"]
    norms = np.linalg.norm(motion.rotations, axis=-1)
    if np.abs(norms - 1.0).max() > 1e-6:
        out.append(f"quaternions not unit (worst norm {norms.flat[np.abs(norms - 1).argmax()]:.6f})")
    if motion.face.min() < 0 or motion.face.max() > 1:
        out.append("face weights outside 0..1")
    rest_rel = Rotation.from_quat(np.tile(sk.rest_rotations, (motion.frames, 1))).inv()
    angles = np.degrees((rest_rel * Rotation.from_quat(motion.rotations.reshape(-1, 4))).magnitude())
    angles = angles.reshape(motion.frames, sk.joint_count).max(axis=0)
    for role, joint in sk.roles.items():
        lim = _limit(role)
        j = sk.index_of[joint]
        if lim is not None and angles[j] > lim:
            out.append(f"{role} turns {angles[j]:.0f} deg from rest (limit {lim:.0f})")
    _, pos = motion.world()
    for side in ("left", "right"):
        s, e, w = (pos[:, sk.role_index(side + r)] for r in ("UpperArm", "LowerArm", "Hand"))
        u, lo = e - s, w - e
        cos = np.sum(u * lo, -1) / (np.linalg.norm(u, axis=-1) * np.linalg.norm(lo, axis=-1))
        flex = np.degrees(np.arccos(np.clip(cos, -1, 1))).max()
        if flex > ELBOW_MAX_FLEX:
            out.append(f"{side} elbow folds {flex:.0f} deg (limit {ELBOW_MAX_FLEX:.0f})")
    out += _wrist_problems(motion)
    for side in ("left", "right"):
        wrist = pos[:, sk.role_index(side + "Hand")]
        speed = np.linalg.norm(np.diff(wrist, axis=0), axis=-1).max(initial=0.0) * motion.fps
        if speed > MAX_WRIST_SPEED:
            out.append(f"{side} wrist moves at {speed:.2f} m/s (limit {MAX_WRIST_SPEED})")
    hands = pos[:, hand_points(motion)]
    torso = _segment_distance(hands, pos[:, sk.role_index("hips")], pos[:, sk.role_index("neck")])
    if torso.min() < TORSO_RADIUS:
        out.append(f"a hand comes {torso.min() * 100:.1f} cm from the spine (inside the torso)")
    for side in ("left", "right"):
        thigh = _segment_distance(hands, pos[:, sk.role_index(side + "UpperLeg")],
                                  pos[:, sk.role_index(side + "LowerLeg")])
        if thigh.min() < THIGH_RADIUS:
            out.append(f"a hand comes {thigh.min() * 100:.1f} cm from the {side} thigh bone")
    if rest is not None:
        out += rest_problems(motion, rest)
    return out


def _wrist_problems(motion: Motion) -> list[str]:
    """Wrist bend (swing of the hand off the forearm) and forearm twist (elbow + wrist joints)."""
    sk, out = motion.skeleton, []
    for side in ("left", "right"):
        lo, hand = sk.role_index(side + "LowerArm"), sk.role_index(side + "Hand")
        axis = sk.offsets[hand] / np.linalg.norm(sk.offsets[hand])
        rest = Rotation.from_quat(sk.rest_rotations[[lo, hand]])
        ql = (rest[0].inv() * Rotation.from_quat(motion.rotations[:, lo])).as_quat()
        qh = (rest[1].inv() * Rotation.from_quat(motion.rotations[:, hand])).as_quat()
        th = twist_angle(qh, axis)
        bend = np.degrees((Rotation.from_quat(qh) * Rotation.from_rotvec(-th[:, None] * axis)).magnitude())
        twist = np.degrees(np.abs(th + twist_angle(ql, axis)))
        if bend.max() > WRIST_MAX_BEND:
            out.append(f"{side} wrist bends {bend.max():.0f} deg (limit {WRIST_MAX_BEND:.0f})")
        if twist.max() > FOREARM_TWIST:
            out.append(f"{side} forearm twists {twist.max():.0f} deg (limit {FOREARM_TWIST:.0f})")
    return out


def rest_problems(motion: Motion, rest: Motion) -> list[str]:
    """Whether the first and last frames match the rest pose (first frame of `rest`)."""
    out = []
    ref = Rotation.from_quat(rest.rotations[0])
    for name, k in (("first", 0), ("last", motion.frames - 1)):
        diff = np.degrees((ref.inv() * Rotation.from_quat(motion.rotations[k])).magnitude()).max()
        move = np.abs(motion.root_translation[k] - rest.root_translation[0]).max()
        if diff > REST_TOLERANCE_DEG or move > REST_TOLERANCE_M or motion.face[k].max() > 0.02:
            out.append(f"{name} frame is not the rest pose ({diff:.1f} deg, {move * 1000:.1f} mm)")
    return out
