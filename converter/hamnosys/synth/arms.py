"""The arms of a HamNoSys clip solved by the realiser's arm solver (converter.realize.arm).

The demo compiler (converter/dictionary/demo/compile.py) turns the key poses into wrist paths, hand
orientations and finger angles; its own two-bone IK aims each elbow at a fixed hint. For the HamNoSys
vocabulary the arms are solved again by `converter.realize.arm.reach` from the same wrist paths and
hand orientations: the elbow takes the swivel a person gives it (down, out and a little back, kept
continuous over the clip), never goes behind the back plane, stays a hinge, and the forearm (not the
wrist) turns to hold the hand's orientation. The reference arm `reach` starts from is the rest pose's
(the clip's first frame), so the rest frames at both ends come back exactly.

The hand's orientation is then kept within the wrist's range: the nearest orientation within
`limits` (wrist bend, forearm twist at elbow and wrist together, degrees), as the demo compiler
does for its own arms (`compile._clamp_wrist`, the one place of that rule).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ...dictionary.demo.compile import _clamp_wrist
from ...motion import Motion
from ...realize.arm import reach
from ...realize.pose import Pose
from ...realize.rig import SIDES
from ...realize.rig import Rig as ArmRig


def solve_arms(motions: list[Motion], rig: ArmRig, limits: tuple[float, float]) -> list[Motion]:
    """The clips with both arms re-solved by `reach` to the same wrist positions and hand orientations
    (fingers, spine and head unchanged). The clips (all on `rig.skeleton`) are solved together, one
    run of frames each (`reach`'s segments), as fast as one long clip: the solver's cost is mostly per
    call, not per frame."""
    if not motions:
        return []
    sk = motions[0].skeleton
    lengths = [m.frames for m in motions]
    runs = np.repeat(np.arange(len(motions)), lengths)
    starts = np.concatenate([[0], np.cumsum(lengths)[:-1]])
    pose = Pose(sk, np.concatenate([m.rotations for m in motions]),
                np.concatenate([m.root_translation for m in motions]))
    for side in SIDES:
        arm = rig.arm(side)
        chain = [arm["UpperArm"], arm["LowerArm"], arm["Hand"]]
        target = pose.position(arm["Hand"]).copy()
        hand_world = pose.world_quat(arm["Hand"]).copy()
        for j in chain:  # the reference arm: each clip's first frame (the rest pose), in all its frames
            pose.set_local_q(j, pose.rotations[starts[runs], j].copy())
        reach(pose, rig, side, target, hand_world=hand_world, segments=runs)
        lo, hand = arm["LowerArm"], arm["Hand"]
        axis = sk.offsets[hand] / np.linalg.norm(sk.offsets[hand])
        rest = Rotation.from_quat(sk.rest_rotations[[lo, hand]])
        lower_local = rest[0].inv() * Rotation.from_quat(pose.rotations[:, lo])
        hand_local = rest[1].inv() * Rotation.from_quat(pose.rotations[:, hand])
        kept = _clamp_wrist(hand_local, lower_local, axis, limits)
        pose.set_local_q(hand, (rest[1] * kept).as_quat())
    return [
        Motion(skeleton=sk, fps=m.fps, rotations=pose.rotations[a:a + m.frames].copy(),
               root_translation=m.root_translation, face=m.face)
        for m, a in zip(motions, starts, strict=True)
    ]
