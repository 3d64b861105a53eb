"""Reaching with one arm: the wrist to a target by two-bone IK, the elbow where a person puts it.

`reach(pose, rig, side, target, hand_world=None, segments=None) -> SwivelSolution` moves the arm of
`side` ("dom" or "ndom") of a `Pose` in place so that its wrist reaches `target` (n, 3) world
positions, one per frame of the pose (consecutive frames, or runs of them numbered by `segments`:
the swivel is kept continuous along them):
- the swivel (the elbow's turn about the shoulder-wrist axis) of the pose's current arm is kept where
  that arm is bent enough to have one or the wrist moves little, else it moves smoothly to the
  natural swivel: the elbow down, out of the body and a little back (NATURAL_OUT, NATURAL_BACK;
  docs/realization.md "Elbow swivel"); `keep_swivel=True` (small corrections such as parting the
  hands) keeps it wherever the arm is bent, however far the wrist moves, and takes the natural one
  where the arm is straight and its swivel means nothing;
- the elbow never goes behind the back plane (body.py) while the wrist is in front of it, unless the
  current arm already did (or by `elbow_allowance` (n,) metres, if given);
- the elbow stays a hinge: the upper arm turns with the swivel (its twist follows), the forearm's
  rotation relative to it changes only in flexion (`TwoBoneSolution.carry`);
- the hand takes `hand_world` (n, 4) world rotations, or keeps its current world orientation; the
  fingers keep their local rotations, the clavicle does not move;
- targets beyond the reach are pulled in softly (converter.ik.soft_reach).
The solver itself (converter/ik.py) knows nothing of bodies; this module gives it the body's axes.
"""

from __future__ import annotations

import numpy as np

from ..ik import HalfSpace, SwivelSolution, solve_two_bone_swivel
from ..quat import quat_inv, quat_mul
from .guard import swing_twist_q
from .pose import Pose
from .rig import Rig

NATURAL_OUT = 0.5  # the natural elbow points along down + NATURAL_OUT x out + NATURAL_BACK x back
NATURAL_BACK = 0.4


def arm_lengths(rig: Rig, side: str) -> tuple[float, float]:
    sk, arm = rig.skeleton, rig.arm(side)
    return float(np.linalg.norm(sk.offsets[arm["LowerArm"]])), float(np.linalg.norm(sk.offsets[arm["Hand"]]))


def stretch(pose: Pose, rig: Rig, side: str) -> np.ndarray:
    """(n,) the shoulder-wrist distance of each frame as a fraction of the arm's length."""
    arm = rig.arm(side)
    l1, l2 = arm_lengths(rig, side)
    return np.linalg.norm(pose.position(arm["Hand"]) - pose.position(arm["UpperArm"]), axis=1) / (l1 + l2)


def soft_start(ratio: float) -> float:
    """Where the reach's soft clamp starts for an arm stretched as far as `ratio`: as far as the
    recording did (up to 99.8 %), else 97 %."""
    return float(np.clip(ratio, 0.97, 0.998))


def reach(pose: Pose, rig: Rig, side: str, target: np.ndarray, hand_world: np.ndarray | None = None,
          segments: np.ndarray | None = None, keep_swivel: bool = False,
          elbow_allowance: np.ndarray | None = None, soft: float | None = None) -> SwivelSolution:
    """See the module docstring. The arm must be an IK chain (`rig.arm_ready(side)`). `soft`: where
    the soft clamp of the reach starts (a fraction of the arm's length); default `soft_start` of
    the largest `stretch` of the pose's frames."""
    arm = rig.arm(side)
    up, lo, hand = arm["UpperArm"], arm["LowerArm"], arm["Hand"]
    body = rig.body
    root, elbow, wrist = pose.position(up), pose.position(lo), pose.position(hand)
    l1, l2 = arm_lengths(rig, side)
    target = np.asarray(target, float)
    # the arm may stretch as far as the recording did (up to 99.8 %), else 97 % before the soft clamp
    soft = soft_start(stretch(pose, rig, side).max()) if soft is None else soft
    axes = body.axes(pose)
    if axes is None:  # no torso frame: the world's down and back, the side from the rig's rest
        down, back = np.array([0.0, -1.0, 0.0]), np.array([0.0, 0.0, -1.0])
        out = np.array([-1.0 if side == "dom" else 1.0, 0.0, 0.0])
    else:
        down, back, out = -axes[0], axes[2], body.out(pose, side, axes)
    keep_out = None
    plane = None if axes is None else body.back_plane(pose, axes)
    if plane is not None:
        point, normal = plane
        depth_of = lambda p: np.sum((p - point) * normal, axis=-1)  # noqa: E731
        allowed = depth_of(elbow) if elbow_allowance is None else np.asarray(elbow_allowance, float)
        keep_out = HalfSpace(point, normal, np.maximum.reduce([np.zeros(len(target)), depth_of(target),
                                                                allowed]))
    pole = down + NATURAL_OUT * out + NATURAL_BACK * back
    sol = solve_two_bone_swivel(
        root, target, l1, l2, recorded_elbow=elbow, recorded_wrist=wrist, pole=pole, fallback_pole=back,
        keep_out=keep_out, soft_start=soft, max_extension=0.999, segments=segments,
        keep_near=0.0 if keep_swivel else 0.1)
    lower_q, hand_q = pose.world_quat(lo), pose.world_quat(hand)
    upper_w, lower_w = sol.carry(pose.world_quat(up), lower_q, elbow - root, wrist - elbow)
    hand_w = hand_q if hand_world is None else np.asarray(hand_world, float)
    lower_w = _pronate(lower_w, hand_w, quat_mul(quat_inv(lower_q), hand_q), sol.lower_dir,
                       rig.skeleton.offsets[hand])
    pose.set_world_chain_q([up, lo, hand], [upper_w, lower_w, hand_w])
    return sol


def _twist_angle(local: np.ndarray, axis: np.ndarray) -> np.ndarray:
    _, tw = swing_twist_q(local, axis)
    return 2 * np.arctan2(tw[..., :3] @ axis, tw[..., 3])


def _pronate(lower_w: np.ndarray, hand_w: np.ndarray, recorded_local: np.ndarray, forearm_dir: np.ndarray,
             forearm_axis: np.ndarray) -> np.ndarray:
    """The forearm turned about its own axis (pronation, supination) so that the wrist's roll, the
    hand's twist relative to the forearm, is the recorded one: the hand's orientation is given, and
    a person turns the forearm, not the wrist, to hold it."""
    axis = forearm_axis / max(float(np.linalg.norm(forearm_axis)), 1e-12)
    local = quat_mul(quat_inv(lower_w), hand_w)
    delta = _twist_angle(local, axis) - _twist_angle(recorded_local, axis)
    delta = (delta + np.pi) % (2 * np.pi) - np.pi
    turn = np.concatenate([forearm_dir * np.sin(0.5 * delta)[:, None], np.cos(0.5 * delta)[:, None]], axis=-1)
    return quat_mul(turn, lower_w)
