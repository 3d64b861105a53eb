"""The hip inflection: the pelvis moves and turns in its own MMS frame, the upper body rides on it,
and the feet stay where they were recorded (two-bone leg IK, converter/ik.py).

The pelvis frame is the MMS torso frame on the hips joint (+x to the signer's back, +y up, +z to
the signer's left; Euler triples ZXY, converter/realize/frames.py), taken from the recorded pelvis
of each frame. When a turn or shift asks a leg to be longer than it is (the recorded legs are
nearly straight), the knees give: the whole body sinks by the least amount that keeps both ankles
within reach, so the feet never slide or lift.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.ndimage import gaussian_filter1d

from ..ik import solve_two_bone
from ..quat import quat_exp, quat_mul, quat_rotate
from ..realize.frames import AXES, CM, mms_euler, mms_frame_q, swing_q
from ..realize.pose import Pose
from ..realize.report import warning
from ..realize.rig import Rig
from .spans import Envelope, Span

MAX_TURN = 0.8  # rad: beyond this the legs cannot twist with both feet planted
SOFT_REACH = 0.998  # of a leg's length: the IK reaches targets exactly up to here
SINK_SMOOTHING = 3.0  # frames (Gaussian sigma): the knees give smoothly
LEGS = ("left", "right")


def _legs(rig: Rig) -> list[tuple[int, int, int]]:
    out = []
    for side in LEGS:
        j = [rig.joint(side + k) for k in ("UpperLeg", "LowerLeg", "Foot")]
        p = rig.skeleton.parents
        if all(x is not None for x in j) and p[j[1]] == j[0] and p[j[2]] == j[1]:
            out.append(tuple(j))
    return out  # type: ignore[return-value]


def hip_delta(spans: Sequence[Span], envelopes: Sequence[Envelope], frames: int, warnings: list[dict]
              ) -> tuple[np.ndarray, np.ndarray]:
    """(T, 3) offset (m) and (T, 3) rotation vector, both in the pelvis's MMS axes."""
    offset, turn = np.zeros((frames, 3)), np.zeros((frames, 3))
    for span, e in zip(spans, envelopes, strict=True):
        reloc, rot = span.value
        rv = mms_euler(*rot).as_rotvec()
        angle = float(np.linalg.norm(rv))
        if angle > MAX_TURN:
            rv *= MAX_TURN / angle
            warnings.append(warning("joint-limit", span.rows[0], f"hiprot turns the hips {angle:.2f} rad; "
                                    f"with the feet planted they turn at most {MAX_TURN:g} rad: limited",
                                    column="hiprot", hint="use a smaller hip rotation"))
        offset[e.at] += e.weight[:, None] * np.asarray(reloc, float) * CM
        turn[e.at] += e.weight[:, None] * rv
    return offset, turn


def apply_hips(pose: Pose, rig: Rig, spans: Sequence[Span], envelopes: Sequence[Envelope],
               warnings: list[dict]) -> Pose:
    """The hip inflection on `pose` (frames of the spans); returns the edited pose (a new one: the
    root moves)."""
    hips = rig.joint("hips")
    if hips is None:
        warnings.append(warning("unsupported", spans[0].rows[0], "hips: this rig has no hips role", "hiprot"))
        return pose
    offset, turn = hip_delta(spans, envelopes, pose.frames, warnings)
    legs = _legs(rig)
    recorded = {leg: (pose.position(leg[0]), pose.position(leg[1]), pose.position(leg[2]),
                      pose.world_quat(leg[2])) for leg in legs}
    w_hips = pose.world_quat(hips)
    frame = mms_frame_q(w_hips)
    # turn: W -> W exp(AXES rv), i.e. rv in the pelvis's MMS axes; shift: through the root
    turned = quat_mul(w_hips, quat_exp(AXES.apply(turn)))
    pose.set_world_chain_q([hips], [turned])
    shift = quat_rotate(frame, offset)
    root = pose.root + shift
    moved = Pose(pose.skeleton, pose.rotations, root)
    if not legs:
        return moved
    sink = _sink(moved, rig, legs, recorded)
    if np.any(sink > 0):
        root = root - sink[:, None] * np.array([0.0, 1.0, 0.0])
        moved = Pose(pose.skeleton, moved.rotations, root)
        short = float(np.minimum(sink, np.maximum(shift[:, 1], 0.0)).max())
        if short > 0.01:
            warnings.append(warning("reach", spans[0].rows[0], "hipreloc: the legs are (almost) straight: "
                                    f"the hips rise up to {short * 100:.1f} cm less than asked",
                                    column="hipreloc", hint="raise the hips less, or not at all"))
    worst = 0.0
    for leg in legs:
        worst = max(worst, _plant(moved, rig, leg, recorded[leg]))
    if worst > 0.01:
        warnings.append(warning("reach", spans[0].rows[0], f"hips: the feet move up to {worst * 100:.1f} cm "
                                "from where they were recorded", column="hipreloc",
                                hint="use a smaller hip offset"))
    return moved


def _sink(pose: Pose, rig: Rig, legs: list[tuple[int, int, int]], recorded: dict) -> np.ndarray:
    """(T,) metres the body sinks so that no leg must be longer than it was recorded (or than
    SOFT_REACH of its length, when that is longer)."""
    sk = rig.skeleton
    need = np.zeros(pose.frames)
    for leg in legs:
        thigh0, _, ankle, _ = recorded[leg]
        length = float(np.linalg.norm(sk.offsets[leg[1]]) + np.linalg.norm(sk.offsets[leg[2]]))
        allowed = np.maximum(np.linalg.norm(thigh0 - ankle, axis=1), SOFT_REACH * length)
        d = pose.position(leg[0]) - ankle
        across = np.hypot(d[:, 0], d[:, 2])
        height = np.sqrt(np.maximum(allowed**2 - across**2, 0.0))
        need = np.maximum(need, d[:, 1] - height)
    need = np.maximum(need, 0.0)
    if len(need) > 1:
        need = np.maximum(need, gaussian_filter1d(need, SINK_SMOOTHING, mode="nearest"))
    return need


def _plant(pose: Pose, rig: Rig, leg: tuple[int, int, int], recorded: tuple) -> float:
    """Two-bone IK of one leg to its recorded ankle, the knee towards where it was recorded (moved
    with the hip), the foot keeping its recorded world orientation. Returns the worst foot drift."""
    thigh, calf, foot = leg
    sk = rig.skeleton
    thigh0, knee0, ankle0, foot_q = recorded
    root = pose.position(thigh)
    l1, l2 = float(np.linalg.norm(sk.offsets[calf])), float(np.linalg.norm(sk.offsets[foot]))
    sol = solve_two_bone(root, ankle0, l1, l2, knee0 + (root - thigh0), soft_start=SOFT_REACH,
                         max_extension=0.999)
    up_q, lo_q = pose.world_quat(thigh), pose.world_quat(calf)
    upper = quat_mul(swing_q(pose.position(calf) - root, sol.upper_dir), up_q)
    lower = quat_mul(swing_q(pose.position(foot) - pose.position(calf), sol.lower_dir), lo_q)
    pose.set_world_chain_q([thigh, calf, foot], [upper, lower, foot_q])
    return float(np.linalg.norm(pose.position(foot) - ankle0, axis=1).max())
