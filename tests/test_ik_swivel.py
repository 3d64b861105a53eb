"""Elbow swivel in the two-bone IK (converter/ik.py): kept, natural, out of a half-space, continuous;
and the bones carried onto a solution with the elbow kept a hinge."""

import numpy as np
from scipy.spatial.transform import Rotation

from converter.ik import (
    HalfSpace,
    natural_bend,
    signed_angle,
    solve_two_bone_swivel,
    swivel_of,
    transport,
)

RNG = np.random.default_rng(11)
L1, L2 = 0.28, 0.26
DOWN, OUT, BACK = np.array([0.0, -1, 0]), np.array([-1.0, 0, 0]), np.array([0.0, 0, -1])
POLE = DOWN + 0.5 * OUT + 0.4 * BACK


def _arm(T=60, bend=1.2):
    """A right arm reaching forward and down, elbow bent `bend` rad, swivel varying smoothly."""
    root = np.zeros((T, 3))
    u = np.linspace(0, 1, T)
    axis = np.stack([-0.2 * u, -0.6 + 0.2 * u, 0.8 - 0.1 * u], 1)
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    d = np.sqrt(L1**2 + L2**2 - 2 * L1 * L2 * np.cos(np.pi - bend))
    wrist = root + d * axis
    bend_dir = natural_bend(root, wrist, POLE, BACK)
    side = np.cross(axis, bend_dir)
    phi = 0.4 * np.sin(2 * np.pi * u)
    a = (L1**2 - L2**2 + d**2) / (2 * d)
    h = np.sqrt(L1**2 - a**2)
    elbow = root + a * axis + h * (np.cos(phi)[:, None] * bend_dir + np.sin(phi)[:, None] * side)
    return root, elbow, wrist


def _solve(root, elbow, wrist, target, **kw):
    return solve_two_bone_swivel(root, target, L1, L2, recorded_elbow=elbow, recorded_wrist=wrist,
                                 pole=POLE, fallback_pole=BACK, soft_start=0.998, max_extension=0.9999, **kw)


def test_the_recorded_wrist_gives_the_recorded_elbow_back():
    root, elbow, wrist = _arm()
    sol = _solve(root, elbow, wrist, wrist)
    np.testing.assert_allclose(sol.elbow, elbow, atol=1e-9)
    np.testing.assert_allclose(sol.wrist, wrist, atol=1e-12)


def test_targets_are_reached_with_the_bone_lengths():
    root, elbow, wrist = _arm()
    target = wrist + RNG.normal(0, 0.03, wrist.shape)
    sol = _solve(root, elbow, wrist, target)
    assert sol.reached.mean() > 0.8
    np.testing.assert_allclose(sol.wrist[sol.reached], target[sol.reached], atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(sol.elbow - root, axis=1), L1, atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(sol.wrist - sol.elbow, axis=1), L2, atol=1e-9)


def test_a_bent_arm_keeps_its_swivel_when_the_wrist_moves():
    root, elbow, wrist = _arm(bend=1.3)
    target = wrist + np.array([0.0, 0.08, 0.0])
    sol = _solve(root, elbow, wrist, target)
    assert sol.kept.min() > 0.99
    # the recorded offset from the natural swivel is what the solution has at the new wrist
    rec = swivel_of(root, wrist, elbow, natural_bend(root, wrist, POLE, BACK))
    new = swivel_of(root, sol.wrist, sol.elbow, natural_bend(root, sol.wrist, POLE, BACK))
    assert np.abs(new - rec).max() < 0.05


def test_a_straight_arm_bent_by_a_large_move_takes_the_natural_swivel():
    root, elbow, wrist = _arm(bend=0.05)  # nearly straight: its swivel says nothing
    target = wrist * 0.6  # pulled in: the elbow must bend a lot
    sol = _solve(root, elbow, wrist, target)
    assert sol.kept.max() < 1e-6
    nat = natural_bend(root, sol.wrist, POLE, BACK)
    np.testing.assert_allclose(sol.bend_dir, nat, atol=1e-9)
    # natural = down and out of the body (for a right arm reaching forward)
    assert np.all(sol.bend_dir @ DOWN > 0.3) and np.all(sol.bend_dir @ OUT > 0.1)


def test_the_elbow_stays_in_front_of_a_back_plane_and_moves_continuously():
    T = 400
    root = np.zeros((T, 3))
    # the wrist rises in front of the shoulder while the recorded elbow points straight back
    u = np.linspace(0, 1, T)
    wrist = np.stack([np.zeros(T), -0.5 + 0.25 * u, 0.05 + 0.05 * u], 1)
    elbow = np.stack([np.zeros(T), -0.26 + 0.1 * u, np.full(T, -0.09)], 1)
    elbow = root + L1 * (elbow - root) / np.linalg.norm(elbow - root, axis=1, keepdims=True)
    plane = HalfSpace(point=np.array([0.0, 0.0, -0.06]), normal=BACK, allowance=0.0)
    free = _solve(root, elbow, wrist, wrist + [0, 0.0, 0.0])
    sol = _solve(root, elbow, wrist, wrist, keep_out=plane, keep_near=0.0)
    depth = (sol.elbow - [0.0, 0.0, -0.06]) @ BACK
    assert ((free.elbow - [0.0, 0.0, -0.06]) @ BACK).max() > 0.01  # without the plane it would go behind
    assert depth.max() <= 1e-6 and sol.limited.any()
    steps = np.linalg.norm(np.diff(sol.elbow, axis=0), axis=1)
    wrist_steps = np.linalg.norm(np.diff(sol.wrist, axis=0), axis=1)
    assert steps.max() < 10 * wrist_steps.max() + 1e-4  # no jump: the elbow moves about as the wrist


def test_the_swivel_never_flips_along_a_path_round_the_shoulder():
    # the wrist circles in front of the shoulder; the recorded elbow follows the natural swivel +90 deg
    T = 720
    ang = np.linspace(0, 2 * np.pi, T)
    root = np.zeros((T, 3))
    wrist = np.stack([0.15 * np.cos(ang), -0.25 + 0.15 * np.sin(ang), np.full(T, 0.3)], 1)
    nat = natural_bend(root, wrist, POLE, BACK)
    axis = wrist / np.linalg.norm(wrist, axis=1, keepdims=True)
    d = np.linalg.norm(wrist, axis=1)
    a = (L1**2 - L2**2 + d**2) / (2 * d)
    elbow = a[:, None] * axis + np.sqrt(L1**2 - a**2)[:, None] * np.cross(axis, nat)
    sol = _solve(root, elbow, wrist, wrist + [0.0, 0.05, 0.0])
    step = signed_angle(transport(sol.bend_dir[:-1], axis[:-1], axis[1:]), sol.bend_dir[1:], axis[1:])
    assert np.abs(step).max() < np.radians(5)


def test_carry_changes_the_elbow_only_about_its_hinge():
    root, elbow, wrist = _arm(T=30, bend=1.0)
    upper_q = Rotation.random(30, random_state=3).as_quat()
    rest_u, rest_l = np.array([L1, 0, 0]), np.array([L2, 0, 0])
    # world rotations consistent with the recorded bones: swing the rest bone onto each direction
    from converter.ik import swing_q

    upper_q = swing_q(np.tile(rest_u, (30, 1)), elbow - root)
    lower_local = swing_q(np.tile(rest_l, (30, 1)), Rotation.from_quat(upper_q).inv().apply(wrist - elbow))
    lower_q = (Rotation.from_quat(upper_q) * Rotation.from_quat(lower_local)).as_quat()
    target = wrist + np.array([0.05, 0.1, -0.05])
    sol = _solve(root, elbow, wrist, target, keep_near=0.0)
    new_u, new_l = sol.carry(upper_q, lower_q, elbow - root, wrist - elbow)
    np.testing.assert_allclose(Rotation.from_quat(new_u).apply(rest_u) / L1, sol.upper_dir, atol=1e-9)
    np.testing.assert_allclose(Rotation.from_quat(new_l).apply(rest_l) / L2, sol.lower_dir, atol=1e-9)
    old_local = Rotation.from_quat(upper_q).inv() * Rotation.from_quat(lower_q)
    new_local = Rotation.from_quat(new_u).inv() * Rotation.from_quat(new_l)
    change = (new_local * old_local.inv()).as_rotvec()
    hinge = Rotation.from_quat(upper_q).inv().apply(np.cross(elbow - root, wrist - elbow))
    hinge /= np.linalg.norm(hinge, axis=1, keepdims=True)
    off = np.linalg.norm(np.cross(change, hinge), axis=1)  # the change's part off the hinge axis
    assert off.max() < 1e-9
