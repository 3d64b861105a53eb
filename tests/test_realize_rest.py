"""Lead-in and lead-out: the signer starts from and returns to the rest pose; rows keep their frames."""

import numpy as np
from scipy.spatial.transform import Rotation
from test_realize_support import plan, row, synthetic_dictionary, two_rows

from converter.realize import LEAD_OUT, RealizeOptions, realize, row_frames
from converter.realize.rest import REST_GLOSS, lowered_arms
from converter.realize.rig import Rig
from converter.realize.transitions import end_velocity

D = synthetic_dictionary()  # has no gest:PAUSENPOSITION: the rest pose is the lowered arms
RIG = Rig(D.skeleton)


def _angle(a, b):
    return (Rotation.from_quat(a.reshape(-1, 4)).inv() * Rotation.from_quat(b.reshape(-1, 4))).magnitude()


def test_the_motion_starts_and_ends_in_the_rest_pose_and_rows_keep_their_frames():
    p = two_rows()
    res = realize(p, D)
    m = res.motion
    assert REST_GLOSS not in D
    f0 = row_frames(p.rows[0], 60)[0]
    rest = lowered_arms(RIG, m.rotations[f0], m.root_translation[f0])
    assert _angle(m.rotations[0], rest).max() < 1e-9
    assert _angle(m.rotations[-1], rest).max() < 1e-9
    assert m.frames == round(p.duration * 60) + 1 + round(LEAD_OUT * 60)
    assert res.spans == tuple(row_frames(r, 60) for r in p.rows)
    clip = D.clip(p.rows[0].gloss)
    assert _angle(m.rotations[f0], clip.rotations[0]).max() < 1e-9  # the first row starts as recorded


def test_the_lowered_arms_hang_beside_the_body():
    q, pos = D.skeleton.fk(lowered_arms(RIG, D.skeleton.rest_rotations, D.skeleton.offsets[0])[None])
    for side, sign in (("dom", -1), ("ndom", 1)):
        arm = RIG.arm(side)
        shoulder, wrist = pos[0, arm["UpperArm"]], pos[0, arm["Hand"]]
        assert wrist[1] < shoulder[1] - 0.4  # well below the shoulder
        assert sign * (wrist[0] - shoulder[0]) > 0  # a little out, clear of the thigh
        assert abs(wrist[0] - shoulder[0]) < 0.15


def test_lead_in_and_out_leave_and_reach_the_rest_pose_at_rest_and_join_the_rows_smoothly():
    p = two_rows()
    m = realize(p, D).motion
    fps = m.fps
    first, last = row_frames(p.rows[0], fps)[0], row_frames(p.rows[-1], fps)[1]
    steps = _angle(m.rotations[:-1], m.rotations[1:]).reshape(m.frames - 1, -1).max(axis=1) * fps
    assert steps[0] < 0.05 * steps[:first].max()  # leaves the rest pose at rest (minimum jerk)
    assert steps[-1] < 0.05 * steps[last:].max()  # and arrives at rest
    peak = np.abs(end_velocity(m.rotations[first:], fps, True)).max() + 1
    for k in (first, last):
        before = end_velocity(m.rotations[k - 1 : k + 1], fps, False)
        after = end_velocity(m.rotations[k : k + 2], fps, True)
        assert np.abs(after - before).max() < 0.25 * peak, k


def test_no_time_before_the_first_row_starts_in_its_pose_and_lead_out_0_holds_the_last():
    p = plan(row(1, "WAVE", 0.0, 0.8))
    m = realize(p, D, RealizeOptions(lead_out=0.0)).motion
    clip = D.clip(p.rows[0].gloss)
    assert m.frames == clip.frames  # nothing after the row
    assert _angle(m.rotations[0], clip.rotations[0]).max() < 1e-9
    short = plan(row(1, "WAVE", 0.1, 0.9))  # 0.1 s: too short to come from the rest pose
    m = realize(short, D).motion
    assert _angle(m.rotations[0], m.rotations[6]).max() < 1e-9  # held, as the row starts
