"""Inflections on synthetic clips: identity, directions in the MMS frames, IK, limits, guard."""

import numpy as np
from scipy.spatial.transform import Rotation
from test_realize_support import plan, row, synthetic_dictionary

from converter.realize import realize
from converter.realize.frames import AXES, mms_euler
from converter.realize.rig import Rig

D = synthetic_dictionary()
SK = D.skeleton
RIG = Rig(SK)
F0, F1 = 0, 48  # WAVE at nominal speed


def _real(infl, gloss="WAVE"):
    """The row's frames F0..F1 (the lead-out to the rest pose after it is not the row's)."""
    res = realize(plan(row(1, gloss, 0.0, 0.8, inflections=infl)), D)
    q, p = res.motion.world()
    return res, q[F0 : F1 + 1], p[F0 : F1 + 1]


BASE, BASE_Q, BASE_P = _real({})
UC = SK.role_index("upperChest")
HAND_R = SK.role_index("rightHand")


def _torso(q):
    return Rotation.from_quat(q[:, UC]) * AXES


def _local(p, q, j):
    """Joint j's position in the torso (MMS) frame."""
    return _torso(q).inv().apply(p[:, j] - p[:, UC])


def test_identity_values_give_back_the_recorded_motion():
    infl = {
        "torsoreloc": (0,) * 6, "headrot": (0, 0, 0), "domshoulderreloc": (0, 0, 0),
        "ndomshoulderreloc": (0, 0, 0), "domhandreloc": (0, 0, 0, 0, 0, 0, 1, 1, 1),
        "ndomhandreloc": (0, 0, 0, 0, 0, 0, 1, 1, 1), "domhandrot": (0, 0, 0), "ndomhandrot": (0, 0, 0),
    }
    res, _, _ = _real(infl)
    d = Rotation.from_quat(res.motion.rotations.reshape(-1, 4)).inv() * Rotation.from_quat(
        BASE.motion.rotations.reshape(-1, 4))
    assert d.magnitude().max() < 1e-6
    assert not res.warnings


def test_hand_translation_moves_the_wrist_along_torso_axes():
    for axis in range(3):
        t = [0.0, 0.0, 0.0]
        t[axis] = 5.0
        _, q, p = _real({"domhandreloc": (*t, 0, 0, 0, 1, 1, 1)})
        shift = _local(p, q, HAND_R) - _local(BASE_P, BASE_Q, HAND_R)
        expect = np.zeros(3)
        expect[axis] = 0.05
        np.testing.assert_allclose(shift, np.broadcast_to(expect, shift.shape), atol=1e-6)


def test_hand_path_scale_and_rotation_about_the_first_point():
    R = mms_euler(0.2, -0.3, 0.1)
    _, q, p = _real({"domhandreloc": (0, 0, 0, 0.2, -0.3, 0.1, 0.5, 0.5, 0.5)})
    rec = _local(BASE_P, BASE_Q, HAND_R)
    expect = rec[0] + R.apply(0.5 * (rec - rec[0]))
    np.testing.assert_allclose(_local(p, q, HAND_R), expect, atol=1e-6)


def test_hand_keeps_its_orientation_relative_to_the_torso_and_fingers_follow():
    _, q, p = _real({"domhandreloc": (0, 8, 4, 0, 0, 0, 1, 1, 1)})
    rel = _torso(q).inv() * Rotation.from_quat(q[:, HAND_R])
    rel0 = _torso(BASE_Q).inv() * Rotation.from_quat(BASE_Q[:, HAND_R])
    assert (rel.inv() * rel0).magnitude().max() < 1e-9
    fingers = RIG.finger_joints("dom")
    np.testing.assert_allclose(
        np.abs(np.sum(realize(plan(row(1, "WAVE", 0.0, 0.8, inflections={
            "domhandreloc": (0, 8, 4, 0, 0, 0, 1, 1, 1)})), D).motion.rotations[:, fingers]
            * BASE.motion.rotations[:, fingers], -1)), 1.0, atol=1e-12)


def test_ik_keeps_bone_lengths_and_the_elbow_side():
    _, q, p = _real({"domhandreloc": (0, 10, -8, 0, 0, 0, 1, 1, 1)})
    up, lo = SK.role_index("rightUpperArm"), SK.role_index("rightLowerArm")
    np.testing.assert_allclose(np.linalg.norm(p[:, lo] - p[:, up], axis=1), np.linalg.norm(SK.offsets[lo]))
    # elbow swivel stays near the recorded one (same side of the shoulder-wrist line)
    def across(pp):
        axis = pp[:, HAND_R] - pp[:, up]
        axis /= np.linalg.norm(axis, axis=1, keepdims=True)
        v = pp[:, lo] - pp[:, up]
        return v - np.sum(v * axis, 1, keepdims=True) * axis
    assert np.all(np.sum(across(p) * across(BASE_P), 1) > 0)


def test_hand_rotation_is_a_delta_in_torso_axes():
    _, q, _ = _real({"domhandrot": (0, 0.5, 0)})
    rel = _torso(q).inv() * Rotation.from_quat(q[:, HAND_R])
    rel0 = _torso(BASE_Q).inv() * Rotation.from_quat(BASE_Q[:, HAND_R])
    D_ = rel * rel0.inv()
    assert (D_ * mms_euler(0, 0.5, 0).inv()).magnitude().max() < 1e-9


def test_shoulder_offset_moves_the_clavicle_end_up():
    _, q, p = _real({"domshoulderreloc": (0, 3, 0)})
    end = SK.role_index("rightUpperArm")
    shift = _local(p, q, end) - _local(BASE_P, BASE_Q, end)
    assert np.all(shift[:, 1] > 0.025)
    assert np.abs(shift[:, 1] - 0.03).max() < 0.006  # a clavicle turns: mostly along the asked axis


def test_torso_rotation_turns_the_upper_chest_by_the_asked_rotation_in_pelvis_axes():
    _, q, p = _real({"torsoreloc": (0, 0, 0, 0, 0.3, 0)})
    hips = SK.role_index("hips")
    pelvis = Rotation.from_quat(BASE_Q[:, hips]) * AXES
    G = pelvis * mms_euler(0, 0.3, 0) * pelvis.inv()
    want = G * Rotation.from_quat(BASE_Q[:, UC])
    assert (want.inv() * Rotation.from_quat(q[:, UC])).magnitude().max() < 1e-9
    # the spine bend is kept: the chest's local rotation moves by a third only
    chest = SK.role_index("chest")
    moved = Rotation.from_quat(BASE_Q[:, chest]).inv() * Rotation.from_quat(q[:, chest])
    assert moved.magnitude().max() < 0.21


def test_torso_offset_moves_the_upper_chest_back():
    _, q, p = _real({"torsoreloc": (5, 0, 0, 0, 0, 0)})
    hips = SK.role_index("hips")
    pelvis = Rotation.from_quat(BASE_Q[:, hips]) * AXES
    shift = pelvis.inv().apply(p[:, UC] - BASE_P[:, UC])
    assert np.all(shift[:, 0] > 0.045) and np.abs(shift[:, 0] - 0.05).max() < 0.005
    # orientation of the upper chest kept
    assert (Rotation.from_quat(BASE_Q[:, UC]).inv() * Rotation.from_quat(q[:, UC])).magnitude().max() < 1e-6


def test_head_rotation_reaches_the_asked_turn():
    head = SK.role_index("head")
    _, q, _ = _real({"headrot": (0, 0.785, 0)}, gloss="NOD")
    base = realize(plan(row(1, "NOD", 0.0, 0.8)), D).motion.world()[0][F0 : F1 + 1]
    F = Rotation.from_quat(base[:, head]) * AXES
    got = F.inv() * Rotation.from_quat(q[:, head]) * AXES  # the new head frame in the old one
    assert (got * mms_euler(0, 0.785, 0).inv()).magnitude().max() < 1e-9
    # +y turns the face (+Z in the world at rest) toward the signer's left (+X)
    face_dir = Rotation.from_quat(q[:, head]).apply([0, 0, 1])
    face0 = Rotation.from_quat(base[:, head]).apply([0, 0, 1])
    assert np.all(np.cross(face0, face_dir)[:, 1] > 0)


def test_limits_clamp_with_a_warning_naming_the_row():
    res, _, _ = _real({"headrot": (0, 3.0, 0)})
    hits = [w for w in res.warnings if w["code"] == "joint-limit" and w["column"] == "headrot"]
    assert hits and hits[0]["row"] == 1


def test_body_guard_keeps_the_hand_out_of_the_torso():
    res, q, p = _real({"domhandreloc": (30, -5, 20, 0, 0, 0, 1, 1, 1)})  # far back and across
    assert any(w["code"] == "body-guard" and w["row"] == 1 for w in res.warnings)
    hips, neck = SK.role_index("hips"), SK.role_index("neck")
    a, b = p[:, hips], p[:, neck]
    u = np.clip(np.sum((p[:, HAND_R] - a) * (b - a), 1) / np.sum((b - a) ** 2, 1), 0, 1)
    dist = np.linalg.norm(p[:, HAND_R] - (a + u[:, None] * (b - a)), axis=1)
    assert dist.min() > RIG.body_radius - 0.02


def test_hand_paths_report_before_and_after():
    res, _, p = _real({"domhandreloc": (0, 10, 0, 0, 0, 0, 1, 1, 1)})
    paths = {(h.row, h.side): h for h in res.hand_paths}
    dom = paths[(1, "dom")]
    np.testing.assert_allclose(dom.before, BASE_P[:, HAND_R], atol=1e-12)
    np.testing.assert_allclose(dom.after, p[:, HAND_R], atol=1e-12)
    assert dom.to_dict()["row"] == 1


def test_wrist_clamp_limits_bend_and_twist_but_keeps_recorded_range():
    from converter.realize.guard import WRIST_BEND, clamp_wrist, swing_twist

    axis = np.array([1.0, 0, 0])
    bend = Rotation.from_rotvec(np.tile([0, 0, 2.5], (4, 1)))
    fixed, clamped = clamp_wrist(bend, Rotation.identity(4), axis)
    assert clamped and np.allclose(fixed.magnitude(), WRIST_BEND)
    small = Rotation.from_rotvec(np.tile([0.5, 0.3, 0.2], (4, 1)))
    same, clamped = clamp_wrist(small, Rotation.identity(4), axis)
    assert not clamped and (same.inv() * small).magnitude().max() < 1e-12
    _, clamped = clamp_wrist(bend, bend, axis)  # the recording bent that far: allowed
    assert not clamped
    sw, tw = swing_twist(small, axis)
    assert (sw * tw * small.inv()).magnitude().max() < 1e-12
    assert np.allclose(np.cross(tw.as_rotvec(), axis), 0, atol=1e-12)
