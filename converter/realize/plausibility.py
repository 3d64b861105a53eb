"""How human the arms and hands of a motion are, measured frame by frame (for tests and benchmarks).

`measure(motion) -> ArmReport`, on any rig with arm roles, using the solids of body.py:
- `elbow_behind`: frames where an elbow is more than ELBOW_BEHIND (3 cm) behind the back plane while
  its wrist is in front of it; `elbow_depth` the deepest such elbow (m; <= 0: none behind);
- `hand_hand`: the deepest overlap of the two hands' capsules (m; <= 0: they never overlap);
- `hand_body`: the deepest overlap of a hand's capsules with the torso, neck or head capsules;
- `joint_limits`: frames where a wrist bends beyond WRIST_BEND or rolls beyond WRIST_TWIST (the
  guard's limits), or an elbow folds beyond ELBOW_FOLD or bends off its hinge by more than
  HINGE_OFF (the bend axis relative to the upper arm, against the rig's rest hinge or, for a
  straight rest arm, the motion's mean hinge);
- `swivel_jumps`: frames where a swivel turns by more than SWIVEL_JUMP (20 deg) in one frame, counted
  where the elbow is bent by at least SWIVEL_BENT at both frames (a straight arm has no swivel to see).
Per-frame flags come back too (`ArmReport.frames_of(name)`) so that a test can name the frames.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..collision import contacts
from ..ik import signed_angle, transport
from ..motion import Motion
from ..quat import quat_inv, quat_mul, quat_rotate
from .body import Body
from .guard import WRIST_BEND, WRIST_TWIST, swing_twist_q
from .pose import Pose
from .rig import SIDES, Rig

ELBOW_BEHIND = 0.03  # m
SWIVEL_JUMP = np.radians(20.0)
SWIVEL_BENT = np.radians(20.0)
ELBOW_FOLD = np.radians(165.0)
HINGE_OFF = np.radians(45.0)


@dataclass(frozen=True)
class ArmReport:
    frames: int
    elbow_behind: int
    elbow_depth: float
    hand_hand: float
    hand_body: float
    joint_limits: int
    swivel_jumps: int
    flags: dict[str, np.ndarray] = field(default_factory=dict, repr=False, compare=False)

    def frames_of(self, name: str) -> np.ndarray:
        """Frame indices flagged by one measure ("elbow_behind", "hand_hand", "hand_body",
        "joint_limits", "swivel_jumps")."""
        return np.flatnonzero(self.flags.get(name, np.zeros(self.frames, bool)))

    def row(self) -> dict:
        return {"elbow_behind": self.elbow_behind, "elbow_depth_cm": round(100 * self.elbow_depth, 2),
                "hand_hand_cm": round(100 * max(self.hand_hand, 0.0), 2),
                "hand_body_cm": round(100 * max(self.hand_body, 0.0), 2),
                "joint_limits": self.joint_limits, "swivel_jumps": self.swivel_jumps}


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-12)


def overlap(A, B) -> np.ndarray:
    """Per frame the deepest overlap (T,) of two capsule sets (-inf where they are not even near)."""
    return contacts(A, B).deepest()[0]


def measure(motion: Motion) -> ArmReport:
    """The measures of the module docstring, over every frame of `motion`."""
    rig = Rig(motion.skeleton)
    body = Body(rig)
    pose = Pose(motion.skeleton, motion.rotations, motion.root_translation, copy=False)
    T = motion.frames
    flags = {k: np.zeros(T, bool) for k in ("elbow_behind", "hand_hand", "hand_body", "joint_limits",
                                            "swivel_jumps")}
    elbow_depth = -np.inf
    plane = body.back_plane(pose)
    solids = body.solids(pose)
    hands = {s: body.hand(pose, s) for s in SIDES}
    hand_body = -np.inf
    for side in SIDES:
        if not rig.arm_ready(side):
            continue
        arm = rig.arm(side)
        s, e, w = (pose.position(arm[k]) for k in ("UpperArm", "LowerArm", "Hand"))
        if plane is not None:
            pt, back = plane
            de, dw = np.sum((e - pt) * back, -1), np.sum((w - pt) * back, -1)
            front = dw < 0
            flags["elbow_behind"] |= front & (de > ELBOW_BEHIND)
            if front.any():
                elbow_depth = max(elbow_depth, float(de[front].max()))
        flags["joint_limits"] |= _limits(pose, rig, side, s, e, w)
        flags["swivel_jumps"] |= _swivel_jumps(s, e, w)
        if solids is not None and hands[side] is not None:
            depth = overlap(hands[side], solids)
            flags["hand_body"] |= depth > 0
            hand_body = max(hand_body, float(depth.max()))
    hand_hand = -np.inf
    if hands.get("dom") is not None and hands.get("ndom") is not None:
        depth = overlap(hands["dom"], hands["ndom"])
        flags["hand_hand"] = depth > 0
        hand_hand = float(depth.max())
    return ArmReport(
        frames=T, elbow_behind=int(flags["elbow_behind"].sum()), elbow_depth=float(elbow_depth),
        hand_hand=hand_hand, hand_body=hand_body, joint_limits=int(flags["joint_limits"].sum()),
        swivel_jumps=int(flags["swivel_jumps"].sum()), flags=flags)


def _flexion(s: np.ndarray, e: np.ndarray, w: np.ndarray) -> np.ndarray:
    u, low = _unit(e - s), _unit(w - e)
    return np.arccos(np.clip(np.sum(u * low, -1), -1.0, 1.0))


def _swivel_jumps(s: np.ndarray, e: np.ndarray, w: np.ndarray) -> np.ndarray:
    axis = _unit(w - s)
    bend = _unit((e - s) - np.sum((e - s) * axis, -1, keepdims=True) * axis)
    step = signed_angle(transport(bend[:-1], axis[:-1], axis[1:]), bend[1:], axis[1:])
    bent = _flexion(s, e, w) >= SWIVEL_BENT
    out = np.zeros(len(s), bool)
    out[1:] = (np.abs(step) > SWIVEL_JUMP) & bent[1:] & bent[:-1]
    return out


def _limits(pose: Pose, rig: Rig, side: str, s, e, w) -> np.ndarray:
    sk = rig.skeleton
    arm = rig.arm(side)
    up, lo, hand = arm["UpperArm"], arm["LowerArm"], arm["Hand"]
    # wrist: the hand's rotation relative to the forearm, split into bend and roll about the forearm
    axis = sk.offsets[hand] / max(float(np.linalg.norm(sk.offsets[hand])), 1e-12)
    local = quat_mul(quat_inv(pose.world_quat(lo)), pose.world_quat(hand))
    swing, twist = swing_twist_q(local, axis)
    bad = (_angle(swing) > WRIST_BEND + 1e-6) | (_angle(twist) > WRIST_TWIST + 1e-6)
    # elbow: folded too far, or bending about an axis off the upper arm's hinge
    flex = _flexion(s, e, w)
    bad |= flex > ELBOW_FOLD
    hinge = _rest_hinge(rig, side)
    bend_axis = quat_rotate(quat_inv(pose.world_quat(up)), np.cross(_unit(e - s), _unit(w - e)))
    bent = flex > SWIVEL_BENT
    if hinge is None and bent.any():
        hinge = _unit(_unit(bend_axis[bent]).mean(axis=0))
    if hinge is not None:
        off = np.arccos(np.clip(np.sum(_unit(bend_axis) * hinge, -1), -1.0, 1.0))
        bad |= bent & (off > HINGE_OFF)
    return bad


def _rest_hinge(rig: Rig, side: str) -> np.ndarray | None:
    """The elbow's hinge axis in the upper arm's frame from the rest pose, when the rest arm is bent."""
    _, pos = rig.skeleton.rest_world()
    q, _ = rig.skeleton.rest_world()
    arm = rig.arm(side)
    s, e, w = (pos[arm[k]] for k in ("UpperArm", "LowerArm", "Hand"))
    n = np.cross(_unit(e - s), _unit(w - e))
    if np.linalg.norm(n) < np.sin(np.radians(10.0)):
        return None
    return quat_rotate(quat_inv(q[arm["UpperArm"]]), _unit(n))


def _angle(q: np.ndarray) -> np.ndarray:
    return 2 * np.arccos(np.clip(np.abs(q[..., 3]), 0.0, 1.0))
