"""The rest pose a signer starts from and returns to (the lead-in before the first row, the lead-out
after the last; docs/realization.md "Lead-in and lead-out").

It is the dictionary's own rest gesture, `gest:PAUSENPOSITION` (upstream's name; its first frame),
when the dictionary has one; else the first row's pose with both arms lowered beside the body (arms
hanging a little out and forward of the thighs, elbows slightly bent, hands in line with the
forearms), made with the same reaching solver the inflections use (arm.py).
"""

from __future__ import annotations

import numpy as np

from ..dictionary.base import Dictionary
from ..face import ARKIT_BLENDSHAPES
from ..gloss import GlossRef
from .arm import arm_lengths, reach
from .pose import Pose
from .rig import SIDES, Rig

REST_GLOSS = GlossRef("gest", "PAUSENPOSITION")
HANG = (0.12, 0.15, 0.93)  # lowered wrist: (out, forward) per unit down, and the fraction of the reach


def rest_pose(dictionary: Dictionary, rig: Rig, first_rot: np.ndarray, first_root: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Local rotations (J, 4), root position (3,) and face weights (52,) of the rest pose (see the
    module docstring); the face is neutral."""
    if REST_GLOSS in dictionary:
        clip = dictionary.clip(REST_GLOSS)
        if clip.skeleton.joint_count == rig.skeleton.joint_count and clip.frames:
            return clip.rotations[0].copy(), clip.root_translation[0].copy(), clip.face[0].copy()
    neutral = np.zeros(len(ARKIT_BLENDSHAPES))
    return lowered_arms(rig, first_rot, first_root), np.array(first_root, float), neutral


def lowered_arms(rig: Rig, rot: np.ndarray, root: np.ndarray) -> np.ndarray:
    """`rot` (J, 4) with both arms hanging relaxed (module docstring)."""
    pose = Pose(rig.skeleton, rot[None], np.asarray(root, float)[None])
    body = rig.body
    axes = body.axes(pose)
    for side in SIDES:
        if not rig.arm_ready(side):
            continue
        arm = rig.arm(side)
        down = -axes[0] if axes is not None else np.array([[0.0, -1.0, 0.0]])
        forward = -axes[2] if axes is not None else np.array([[0.0, 0.0, 1.0]])
        out = body.out(pose, side) if axes is not None else np.array([[-1.0 if side == "dom" else 1.0, 0, 0]])
        out_k, fwd_k, frac = HANG
        direction = down + out_k * out + fwd_k * forward
        direction /= np.linalg.norm(direction, axis=-1, keepdims=True)
        l1, l2 = arm_lengths(rig, side)
        target = pose.position(arm["UpperArm"]) + direction * frac * (l1 + l2)
        reach(pose, rig, side, target)
        pose.set_local_q(arm["Hand"], rig.skeleton.rest_rotations[arm["Hand"]][None])
    return pose.rotations[0]
