"""Realisation: retiming, composition, holds, arm overrides, transitions, mirror."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from test_realize_support import ArmOverride, plan, row, synthetic_dictionary, two_rows

from converter.gloss import GlossRef
from converter.realize import LEAD_OUT, RealizeOptions, realize, row_frames
from converter.realize.mirror import mirror_motion
from converter.realize.rig import Rig
from converter.realize.transitions import end_velocity

D = synthetic_dictionary()


def _angle(a, b):
    return Rotation.from_quat(a.reshape(-1, 4)).inv() * Rotation.from_quat(b.reshape(-1, 4))


def test_rows_are_placed_on_the_output_frames_with_clip_ends_at_row_ends():
    res = realize(two_rows(), D)
    m = res.motion
    clip = D.clip(GlossRef("signs", "WAVE"))
    f0, f1 = row_frames(two_rows().rows[0], 60)
    assert (f0, f1) == (12, 60)
    assert _angle(m.rotations[f0], clip.rotations[0]).magnitude().max() < 1e-9
    assert _angle(m.rotations[f1], clip.rotations[-1]).magnitude().max() < 1e-9
    assert m.frames == 151 + round(LEAD_OUT * 60)  # the plan's 2.5 s, then the return to the rest pose
    assert [a.row for a in m.annotations] == [1, 2]
    np.testing.assert_allclose(m.face[f0], clip.face[0])


def test_nominal_speed_gives_back_the_recorded_frames():
    p = plan(row(1, "WAVE", 0.0, 0.8))  # 49 frames at 60 fps
    m = realize(p, D).motion
    clip = D.clip(GlossRef("signs", "WAVE"))
    assert _angle(m.rotations[:49], clip.rotations).magnitude().max() < 1e-9
    np.testing.assert_allclose(m.root_translation[:49], clip.root_translation, atol=1e-12)


def test_retiming_slerps_between_recorded_frames():
    p = plan(row(1, "WAVE", 0.0, 1.6))  # twice as slow: odd output frames are midpoints
    m = realize(p, D).motion
    clip = D.clip(GlossRef("signs", "WAVE"))
    mid = Rotation.from_quat(clip.rotations[:-1].reshape(-1, 4))
    nxt = Rotation.from_quat(clip.rotations[1:].reshape(-1, 4))
    half = mid * Rotation.from_rotvec((mid.inv() * nxt).as_rotvec() * 0.5)
    got = Rotation.from_quat(m.rotations[1:96:2].reshape(-1, 4))
    assert (got.inv() * half).magnitude().max() < 1e-9


def test_transitions_are_velocity_continuous_at_both_joins():
    res = realize(two_rows(), D)
    m = res.motion
    fps = m.fps
    end1, start2 = 60, 90  # row 1 ends at frame 60, row 2 starts at frame 90
    w_before = end_velocity(m.rotations[end1 - 1 : end1 + 1], fps, False)
    w_after = end_velocity(m.rotations[end1 : end1 + 2], fps, True)
    w_in = end_velocity(m.rotations[start2 - 1 : start2 + 1], fps, False)
    w_out = end_velocity(m.rotations[start2 : start2 + 2], fps, True)
    # the velocity changes by no more than one frame's worth of acceleration
    peak = np.abs(end_velocity(m.rotations, fps, True)).max() + 1
    assert np.abs(w_after - w_before).max() < 0.25 * peak
    assert np.abs(w_out - w_in).max() < 0.25 * peak
    # inside the gap the angle steps change gradually (no spike): bounded second difference
    steps = _angle(m.rotations[:-1], m.rotations[1:]).magnitude().reshape(m.frames - 1, -1)
    gap = steps[end1 - 1 : start2 + 1]
    assert np.abs(np.diff(gap, axis=0)).max() < 0.2 * gap.max()


def test_hold_keeps_the_previous_rows_last_pose():
    p = plan(row(1, "WAVE", 0.0, 0.8), row(2, None, 1.0, 1.5, hold=True), row(3, "NOD", 1.7, 2.3))
    m = realize(p, D).motion
    f0, f1 = row_frames(p.rows[1], 60)
    for f in range(f0, f1 + 1):
        assert _angle(m.rotations[f], m.rotations[48]).magnitude().max() < 1e-9
    assert m.annotations[1].hold


def test_hold_first_is_a_clear_error():
    with pytest.raises(ValueError, match="row 1"):
        realize(plan(row(1, None, 0.0, 0.5, hold=True)), D)


def test_arm_override_replaces_one_arm_only():
    arms = (ArmOverride("dom", GlossRef("signs", "BOTH")),)
    p = plan(row(1, "NOD", 0.0, 1.0, arms=arms))
    m = realize(p, D).motion
    rig = Rig(D.skeleton)
    right = rig.arm_joints("dom")
    left = rig.arm_joints("ndom")
    both = D.clip(GlossRef("signs", "BOTH"))
    nod = D.clip(GlossRef("signs", "NOD"))
    # the ends of the row are the ends of both clips
    assert _angle(m.rotations[60, right], both.rotations[-1, right]).magnitude().max() < 1e-9
    assert _angle(m.rotations[60, left], nod.rotations[-1, left]).magnitude().max() < 1e-9
    head = D.skeleton.role_index("head")
    assert _angle(m.rotations[60, [head]], nod.rotations[-1, [head]]).magnitude().max() < 1e-9
    np.testing.assert_allclose(m.face[60], nod.face[-1])


def test_arm_hold_keeps_that_arm_while_the_body_signs():
    arms = (ArmOverride("ndom", None, hold=True),)
    p = plan(row(1, "BOTH", 0.0, 1.0), row(2, "NOD", 1.2, 2.0, arms=arms))
    m = realize(p, D).motion
    left = Rig(D.skeleton).arm_joints("ndom")
    for f in range(72, 121):
        assert _angle(m.rotations[f, left], m.rotations[60, left]).magnitude().max() < 1e-9


def test_unknown_gloss_names_the_row():
    with pytest.raises(ValueError, match="row 4.*NOPE"):
        realize(plan(row(4, "NOPE", 0.0, 0.5)), D)


def test_fps_option_changes_the_frame_grid():
    m = realize(two_rows(), D, RealizeOptions(fps=30)).motion
    assert m.fps == 30 and m.frames == 76 + round(LEAD_OUT * 30)


def test_mirror_swaps_sides_and_reflects():
    res = realize(two_rows(), D)
    mir = realize(two_rows(), D, RealizeOptions(mirror=True)).motion
    _, pos = res.motion.world()
    _, mpos = mir.world()
    rig = Rig(D.skeleton)
    partner = rig.mirror_map
    # mirrored positions = reflected positions of the partner joints (the avatar is symmetric)
    expect = pos[:, partner] * np.array([-1, 1, 1])
    assert np.abs(mpos - expect).max() < 2e-3
    # twice is the identity
    back = mirror_motion(mir, rig)
    assert _angle(back.rotations, res.motion.rotations).magnitude().max() < 1e-9
    # face columns swapped: mouthSmileLeft -> mouthSmileRight
    np.testing.assert_allclose(mir.face[:, 24], res.motion.face[:, 23])


def test_compound_parts_play_in_their_slots_and_name_their_row():
    parts = (row(5, "WAVE", 0.0, 0.5, part=0), row(5, "NOD", 0.7, 1.2, part=1))
    m = realize(plan(*parts), D).motion
    assert [(a.row, a.part_of) for a in m.annotations] == [(5, 5), (5, 5)]
    nod = D.clip(GlossRef("signs", "NOD"))
    assert _angle(m.rotations[42], nod.rotations[0]).magnitude().max() < 1e-9
    assert _angle(m.rotations[72], nod.rotations[-1]).magnitude().max() < 1e-9


def test_root_translation_and_face_are_carried_through_and_smooth():
    m = realize(two_rows(), D).motion
    wave = D.clip(GlossRef("signs", "WAVE"))
    np.testing.assert_allclose(m.root_translation[12], wave.root_translation[0], atol=1e-12)
    assert np.all((m.face >= 0) & (m.face <= 1))
    v = np.diff(m.root_translation, axis=0) * 60
    assert np.abs(np.diff(v, axis=0)).max() < 0.2  # m/s per frame: no jumps at the joins


def test_empty_plan_gives_one_rest_frame():
    from converter.timeline.plan import Plan

    m = realize(Plan(rows=(), duration=0.0), D).motion
    assert m.frames == 1


def test_bad_fps_is_a_clear_error():
    with pytest.raises(ValueError, match="fps"):
        realize(two_rows(), D, RealizeOptions(fps=0))


def test_hand_paths_cover_every_row_and_follow_the_mirror():
    res = realize(two_rows(), D)
    mir = realize(two_rows(), D, RealizeOptions(mirror=True))
    rows = {(h.row, h.side) for h in res.hand_paths}
    assert rows == {(1, "dom"), (1, "ndom"), (2, "dom"), (2, "ndom")}
    a = {(h.row, h.side): h for h in res.hand_paths}
    b = {(h.row, h.side): h for h in mir.hand_paths}
    np.testing.assert_allclose(b[(1, "dom")].after, a[(1, "dom")].after * [-1, 1, 1], atol=2e-3)


def test_rows_that_meet_are_blended_not_popped():
    p = plan(row(1, "WAVE", 0.0, 0.8), row(2, "BOTH", 0.8, 1.8))  # no transition at all
    m = realize(p, D).motion
    steps = _angle(m.rotations[:-1], m.rotations[1:]).magnitude().reshape(m.frames - 1, -1).max(axis=1)
    wave = D.clip(GlossRef("signs", "WAVE"))
    both = D.clip(GlossRef("signs", "BOTH"))
    jump = _angle(wave.rotations[-1], both.rotations[0]).magnitude().max()
    assert jump > 0.5  # the clips really do not meet
    assert steps[45:55].max() < 0.5 * jump  # spread over the blend, no single-frame pop
    # the rest of the next row is its clip
    assert _angle(m.rotations[108], both.rotations[-1]).magnitude().max() < 1e-9


def test_batched_gaps_equal_the_single_gap_reference():
    from converter.realize.transitions import fill_gap, fill_gap_linear, fill_gaps

    rng = np.random.default_rng(3)
    J = 5
    before = Rotation.from_rotvec(np.cumsum(rng.normal(0, 0.05, (8 * J, 3)), 0)).as_quat().reshape(8, J, 4)
    after = Rotation.from_rotvec(rng.normal(0, 0.5, (6 * J, 3))).as_quat().reshape(6, J, 4)
    gap = 9
    rot = np.concatenate([before, np.zeros((gap, J, 4)), after])
    root = np.concatenate([rng.normal(size=(8, 3)), np.zeros((gap, 3)), rng.normal(size=(6, 3))])
    face = np.concatenate([rng.uniform(size=(8, 52)), np.zeros((gap, 52)), rng.uniform(size=(6, 52))])
    fill_gaps(rot, root, face, np.array([7]), np.array([7 + gap + 1]), np.array([True]), np.array([True]), 60)
    ref = fill_gap(before, after, gap, 60)
    assert (Rotation.from_quat(rot[8:17].reshape(-1, 4)).inv()
            * Rotation.from_quat(ref.reshape(-1, 4))).magnitude().max() < 1e-9
    np.testing.assert_allclose(root[8:17], fill_gap_linear(root[:8], root[17:], gap, 60), atol=1e-12)
    np.testing.assert_allclose(face[8:17], np.clip(fill_gap_linear(face[:8], face[17:], gap, 60), 0, 1),
                               atol=1e-12)


def test_a_fast_arm_end_is_carried_a_bounded_swing_and_velocity_continuous():
    """A clip ending at 5 rad/s into a still next clip: carried on for tau = 0.15 s the joint would swing
    0.46 rad past its end and come back; an arm joint (bounded) swings at most MAX_SWING, leaving with
    the clip's own velocity; a joint not bounded keeps the full carry."""
    from converter.realize.transitions import CARRY_PEAK, MAX_SWING, fill_gaps

    fps, w, gap = 60.0, 5.0, 29
    angles = w * (np.arange(8) - 7) / fps  # ends at the identity, turning at w about x
    before = Rotation.from_rotvec(np.repeat(angles, 2)[:, None] * [1.0, 0, 0]).as_quat().reshape(8, 2, 4)
    after = np.tile([0.0, 0, 0, 1], (6, 2, 1))
    rot = np.concatenate([before, np.zeros((gap, 2, 4)), after])
    root, face = np.zeros((len(rot), 3)), np.zeros((len(rot), 52))
    yes = np.array([True])
    fill_gaps(rot, root, face, np.array([7]), np.array([7 + gap + 1]), yes, yes, fps,
              bounded=np.array([True, False]))
    swing = Rotation.from_quat(rot[8 : 8 + gap].reshape(-1, 4)).as_rotvec().reshape(gap, 2, 3)[..., 0]
    assert swing[:, 0].max() <= MAX_SWING + 1e-9
    assert swing[:, 0].max() > 0.9 * MAX_SWING * (1 - 0.2)  # it does swing on, eased by the blend
    assert swing[:, 1].max() > 0.6 * CARRY_PEAK * w * 0.15  # unbounded: most of the full carry
    assert abs(swing[0, 0] * fps - w) < 0.15 * w  # the first made-up step leaves at the clip's speed
