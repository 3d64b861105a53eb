"""Inflections of one row, in upstream's order: torso, head, shoulders, hand path, hand rotation.

Each step edits the row's `Pose` minimally (the group's values in MMS units; docs/realization.md).
`baseline` is the row's retimed, uninflected pose: hand paths and hand orientations are taken from
it, relative to the torso, so the hands ride on an inflected torso. Identity values are skipped (the
recorded motion comes back exactly); out-of-limit asks are clamped with a warning naming the row.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from scipy.spatial.transform import Rotation

from ..ik import swing
from ..mms.columns import INFLECTION_GROUPS, group_identity
from ..quat import quat_inv, quat_mul, quat_rotate
from .arm import reach
from .frames import CM, mms_euler, mms_frame, mms_frame_q, power, world_delta
from .guard import GUARD_TOLERANCE, MAX_DELTA, WRIST_BEND, WRIST_TWIST, Capsule, clamp_rotation, clamp_wrist
from .pose import Pose
from .report import warning
from .rig import Rig

ORDER = (
    "torsoreloc", "headrot", "domshoulderreloc", "ndomshoulderreloc",
    "domhandreloc", "ndomhandreloc", "domhandrot", "ndomhandrot",
)
IDENTITY_OF = {g: group_identity(g) for g in INFLECTION_GROUPS}
IDENTITY = {len(v): v for v in IDENTITY_OF.values()}  # by group size (9, 6, 3)


def is_identity(values: tuple[float, ...]) -> bool:
    return tuple(float(v) for v in values) == IDENTITY.get(len(values))


def _frame(pose: Pose, j: int) -> Rotation:
    return mms_frame(pose.world_quat(j))


def _spread(pose: Pose, chain: list[int], G: Rotation) -> None:
    """Turn a parent-to-child chain by the world rotation G shared evenly: joint k of n turns by
    G^(k/n), so the chain keeps its recorded bend and its last joint turns by exactly G."""
    n = len(chain)
    worlds = [pose.world_rot(j) for j in chain]
    pose.set_world_chain(chain, [power(G, (k + 1) / n) * w for k, w in enumerate(worlds)])


def _limited(group: str, rot: Rotation, row: int, warnings: list[dict]) -> Rotation:
    rot, clamped = clamp_rotation(rot, MAX_DELTA[group])
    if clamped:
        warnings.append(warning(
            "joint-limit", row, f"{group}: the asked rotation exceeds a human joint range; "
            f"limited to {MAX_DELTA[group]:.2f} rad", column=group,
            hint="use a smaller angle"))
    return rot


def torso(pose: Pose, rig: Rig, values: tuple[float, ...], row: int, warnings: list[dict]) -> None:
    """Upper-chest offset (cm) and rotation (rad) in pelvis axes, spread over the spine bones.

    The rotation G (world) is shared evenly: joint k of n turns by G^(k/n), so the recorded bend is
    kept and the upper chest turns by exactly G. The offset then bends the lower spine joints towards
    the target (the chain cannot stretch) while the upper chest keeps its new orientation.
    """
    chain = rig.spine_chain
    hips = rig.joint("hips")
    if not chain or hips is None:
        warnings.append(warning("unsupported", row, "torsoreloc: this rig has no spine roles", "torsoreloc"))
        return
    n = len(chain)
    pelvis = _frame(pose, hips)
    G = world_delta(pelvis, _limited("torsoreloc", mms_euler(*values[3:6]), row, warnings))
    _spread(pose, chain, G)
    offset = np.asarray(values[:3], float) * CM
    if not np.any(offset) or n < 2:
        return
    top, base = chain[-1], chain[0]
    top_world = pose.world_rot(top)
    target = pose.position(top) + pelvis.apply(offset)
    benders = chain[:-1]
    for _ in range(4):  # each pass removes most of the remaining error (a few mm after two)
        base_pos = pose.position(base)
        _spread(pose, benders, swing(pose.position(top) - base_pos, target - base_pos))
    pose.set_world_chain([top], [top_world])


def head(pose: Pose, rig: Rig, values: tuple[float, ...], row: int, warnings: list[dict]) -> None:
    """Head rotation in the head's own MMS axes, spread over neck and head, reaching the asked turn."""
    chain = rig.neck_chain
    if not chain:
        warnings.append(warning("unsupported", row, "headrot: this rig has no head role", "headrot"))
        return
    G = world_delta(_frame(pose, chain[-1]), _limited("headrot", mms_euler(*values), row, warnings))
    _spread(pose, chain, G)


def shoulder(pose: Pose, rig: Rig, side: str, values: tuple[float, ...], row: int,
             warnings: list[dict]) -> None:
    """The clavicle turns so that its end (the shoulder joint) moves by the offset (torso axes, cm)."""
    arm = rig.arm(side)
    clav, end, top = arm["Shoulder"], arm["UpperArm"], rig.joint("upperChest")
    group = side + "shoulderreloc"
    if clav is None or end is None or top is None:
        warnings.append(warning("unsupported", row, f"{group}: this rig has no clavicle role", group))
        return
    c, e = pose.position(clav), pose.position(end)
    target = e + _frame(pose, top).apply(np.asarray(values, float) * CM)
    Q = swing(e - c, target - c)
    pose.set_world_chain([clav], [Q * pose.world_rot(clav)])


def hand_path(pose: Pose, baseline: Pose, rig: Rig, side: str, values: tuple[float, ...], row: int,
              warnings: list[dict]) -> None:
    """Wrist path p' = t + p0 + R S (p - p0) in the torso frame of each frame; the arm reaches it
    (arm.py: the recorded swivel where it has one, else a natural one, never behind the back); the
    hand keeps its recorded orientation relative to the torso."""
    arm = rig.arm(side)
    group = side + "handreloc"
    top = rig.joint("upperChest")
    if not rig.arm_ready(side) or top is None:
        warnings.append(warning("unsupported", row, f"{group}: this rig lacks arm roles", group))
        return
    hand = arm["Hand"]
    rec_frame, cur_frame = mms_frame_q(baseline.world_quat(top)), mms_frame_q(pose.world_quat(top))
    p = quat_rotate(quat_inv(rec_frame), baseline.position(hand) - baseline.position(top))
    p0 = p[0]
    t = np.asarray(values[:3], float) * CM
    R = mms_euler(*values[3:6])
    S = np.asarray(values[6:9], float)
    local_target = t + p0 + R.apply((p - p0) * S)
    target = pose.position(top) + quat_rotate(cur_frame, local_target)

    hips, neck = rig.joint("hips"), rig.joint("neck")
    if hips is not None and neck is not None:
        capsule = Capsule(pose.position(hips), pose.position(neck), rig.body_radius)
        recorded_world = pose.position(top) + quat_rotate(cur_frame, p)
        target, pushed = capsule.push_out(target, recorded_world)
        if pushed > GUARD_TOLERANCE:
            warnings.append(warning(
                "body-guard", row, f"{group}: the hand path went {pushed * 100:.1f} cm into the body; "
                "kept outside the torso", column=group, hint="move the hand further from the body"))

    # the hand keeps its recorded orientation relative to the torso
    hand_world = quat_mul(quat_mul(cur_frame, quat_inv(rec_frame)), baseline.world_quat(hand))
    sol = reach(pose, rig, side, target, hand_world)
    if not sol.reached.all():
        miss = float(np.linalg.norm(sol.wrist - target, axis=1).max())
        if miss > GUARD_TOLERANCE:
            warnings.append(warning(
                "reach", row, f"{group}: the hand path leaves the arm's reach by up to {miss * 100:.1f} cm; "
                "the arm stops just short of full extension", column=group))
    _check_wrist(pose, baseline, hand, row, group, warnings)


def hand_rotation(pose: Pose, baseline: Pose, rig: Rig, side: str, values: tuple[float, ...], row: int,
                  warnings: list[dict]) -> None:
    """Spine2^-1 Hand' = D (Spine2^-1 Hand): the delta in torso axes, on the hand's current orientation."""
    arm = rig.arm(side)
    group = side + "handrot"
    hand, top = arm["Hand"], rig.joint("upperChest")
    if hand is None or top is None:
        warnings.append(warning("unsupported", row, f"{group}: this rig lacks hand roles", group))
        return
    D = _limited(group, mms_euler(*values), row, warnings)
    G = world_delta(_frame(pose, top), D)
    pose.set_world_chain([hand], [G * pose.world_rot(hand)])
    _check_wrist(pose, baseline, hand, row, group, warnings)


def _check_wrist(pose: Pose, baseline: Pose, hand: int, row: int, group: str, warnings: list[dict]) -> None:
    angle = 2 * np.arccos(np.minimum(np.abs(pose.rotations[:, hand, 3]), 1.0))
    if angle.max() <= min(WRIST_BEND, WRIST_TWIST):  # within both limits whatever the split
        return
    local = Rotation.from_quat(pose.rotations[:, hand])
    rec = Rotation.from_quat(baseline.rotations[:, hand])
    fixed, clamped = clamp_wrist(local, rec, pose.skeleton.offsets[hand])
    if clamped:
        pose.set_local(hand, fixed)
        warnings.append(warning(
            "joint-limit", row, f"{group}: the wrist would bend beyond a human range; limited",
            column=group, hint="use a smaller hand rotation"))


def apply_inflections(pose: Pose, baseline: Pose, rig: Rig, inflections: Mapping[str, tuple[float, ...]],
                      row: int, warnings: list[dict]) -> list[str]:
    """Apply a row's inflection groups in upstream's order; returns the groups applied."""
    done = []
    for group in ORDER:
        values = inflections.get(group)
        if values is None or is_identity(values):
            continue
        if len(values) != len(IDENTITY_OF[group]) or not np.all(np.isfinite(values)):
            need = len(IDENTITY_OF[group])
            raise ValueError(f"row {row}: {group} needs {need} finite values, got {values}")
        if group == "torsoreloc":
            torso(pose, rig, values, row, warnings)
        elif group == "headrot":
            head(pose, rig, values, row, warnings)
        elif group.endswith("shoulderreloc"):
            shoulder(pose, rig, group[: -len("shoulderreloc")], values, row, warnings)
        elif group.endswith("handreloc"):
            hand_path(pose, baseline, rig, group[: -len("handreloc")], values, row, warnings)
        else:
            hand_rotation(pose, baseline, rig, group[: -len("handrot")], values, row, warnings)
        done.append(group)
    return done
