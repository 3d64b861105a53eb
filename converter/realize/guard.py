"""Keeping poses human: joint limits on asked rotations, the body guard (hands outside the torso)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from ..quat import quat_inv, quat_mul

# Largest rotation an inflection may add (radians). Beyond these a human joint chain breaks.
MAX_DELTA = {"torsoreloc": 0.9, "headrot": 1.4, "domhandrot": 1.75, "ndomhandrot": 1.75}
WRIST_BEND = 1.6  # rad: hand vs forearm, bending (flexion, deviation); the recording may go further
WRIST_TWIST = 2.0  # rad: roll about the forearm (pronation, supination)
GUARD_TOLERANCE = 0.005  # m: pushes smaller than this are not worth a warning


def clamp_rotation(rot: Rotation, limit: float) -> tuple[Rotation, bool]:
    """The rotation, its angle clamped to `limit` (same axis); whether it was clamped."""
    rv = rot.as_rotvec()
    angle = float(np.linalg.norm(rv))
    if angle <= limit:
        return rot, False
    return Rotation.from_rotvec(rv * (limit / angle)), True


def swing_twist_q(q: np.ndarray, axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """xyzw rotations (..., 4) split as q = swing * twist, twist about the unit `axis` (local)."""
    proj = np.sum(q[..., :3] * axis, axis=-1, keepdims=True) * axis
    tw = np.concatenate([proj, q[..., 3:]], axis=-1)
    n = np.linalg.norm(tw, axis=-1, keepdims=True)
    tw = np.where(n > 1e-12, tw / np.maximum(n, 1e-300), [0.0, 0.0, 0.0, 1.0])
    return quat_mul(q, quat_inv(tw)), tw


def swing_twist(rot: Rotation, axis: np.ndarray) -> tuple[Rotation, Rotation]:
    """rot = swing * twist, twist about the unit `axis` (local), swing perpendicular to it."""
    sw, tw = swing_twist_q(rot.as_quat(), axis)
    return Rotation.from_quat(sw), Rotation.from_quat(tw)


def _cap(rot: Rotation, recorded: Rotation, limit: float) -> tuple[Rotation, np.ndarray]:
    rv = rot.as_rotvec()
    angle = np.linalg.norm(rv, axis=1)
    cap = np.maximum(limit, recorded.magnitude())
    over = angle > cap + 1e-9
    rv[over] *= (cap[over] / angle[over])[:, None]
    return Rotation.from_rotvec(rv), over


def clamp_wrist(local: Rotation, recorded: Rotation, forearm_axis: np.ndarray) -> tuple[Rotation, bool]:
    """Hand local rotations (relative to the forearm, rest = identity) kept human: the bend (swing)
    within WRIST_BEND and the roll about the forearm (twist) within WRIST_TWIST, or within what the
    recording itself did."""
    axis = forearm_axis / np.linalg.norm(forearm_axis)
    sw, tw = swing_twist(local, axis)
    rsw, rtw = swing_twist(recorded, axis)
    sw2, over_s = _cap(sw, rsw, WRIST_BEND)
    tw2, over_t = _cap(tw, rtw, WRIST_TWIST)
    if not (over_s.any() or over_t.any()):
        return local, False
    return sw2 * tw2, True


@dataclass(frozen=True)
class Capsule:
    """The torso as a capsule around the hips-neck segment (per frame)."""

    bottom: np.ndarray  # (n, 3)
    top: np.ndarray  # (n, 3)
    radius: float

    def _axis_point(self, p: np.ndarray) -> np.ndarray:
        seg = self.top - self.bottom
        u = np.sum((p - self.bottom) * seg, axis=1) / np.maximum(np.sum(seg * seg, axis=1), 1e-12)
        return self.bottom + np.clip(u, 0.0, 1.0)[:, None] * seg

    def distance(self, p: np.ndarray) -> np.ndarray:
        return np.linalg.norm(p - self._axis_point(p), axis=1)

    def push_out(self, target: np.ndarray, recorded: np.ndarray) -> tuple[np.ndarray, float]:
        """Targets moved radially out to max(own depth, min(radius, the recorded hand's depth)).

        Recorded contact with the body stays possible; an edit cannot push the hand deeper than the
        recording did. Returns the targets and the largest push (m). Continuous in the inputs.
        """
        axis_pt = self._axis_point(target)
        off = target - axis_pt
        d = np.linalg.norm(off, axis=1)
        floor = np.minimum(self.radius, self.distance(recorded))
        need = np.maximum(floor - d, 0.0)
        if not np.any(need > 0):
            return target, 0.0
        direction = off / np.maximum(d, 1e-9)[:, None]
        out = target + direction * need[:, None]
        return out, float(need.max())
