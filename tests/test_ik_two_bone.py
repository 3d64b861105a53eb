"""Two-bone IK and bone aiming (converter/ik.py)."""

import numpy as np
from scipy.spatial.transform import Rotation

from converter.ik import aim_chain, soft_reach, solve_two_bone, swing
from converter.skeleton import Skeleton

RNG = np.random.default_rng(7)


def _arm(T=200):
    root = np.zeros((T, 3))
    ang = np.linspace(0, 2 * np.pi, T)
    target = np.stack([0.3 + 0.1 * np.cos(ang), -0.2 + 0.1 * np.sin(ang), 0.15 * np.sin(2 * ang)], axis=1)
    pole = np.tile([0.2, -0.3, -0.4], (T, 1))
    return root, target, pole


def test_reachable_targets_are_reached_with_bone_lengths_kept():
    root, target, pole = _arm()
    s = solve_two_bone(root, target, 0.28, 0.26, pole)
    assert s.reached.all()
    np.testing.assert_allclose(s.wrist, target, atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(s.elbow - root, axis=1), 0.28, atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(s.wrist - s.elbow, axis=1), 0.26, atol=1e-9)


def test_elbow_stays_on_the_hint_side_of_the_arm_plane():
    root, target, pole = _arm()
    s = solve_two_bone(root, target, 0.28, 0.26, pole)
    axis = (target - root) / np.linalg.norm(target - root, axis=1, keepdims=True)
    hint = pole - root
    across = hint - np.sum(hint * axis, 1, keepdims=True) * axis
    assert np.all(np.sum((s.elbow - root) * across, axis=1) > 0)


def test_recorded_elbow_as_hint_gives_the_recorded_elbow_back():
    T = 50
    up = Rotation.random(T, random_state=1).apply([0.28, 0, 0])
    lo = Rotation.random(T, random_state=2).apply([0.26, 0, 0])
    root = RNG.normal(size=(T, 3))
    elbow = root + up
    wrist = elbow + lo
    s = solve_two_bone(root, wrist, 0.28, 0.26, elbow, soft_start=0.998, max_extension=0.9999)
    ok = s.reached
    np.testing.assert_allclose(s.elbow[ok], elbow[ok], atol=1e-7)


def test_out_of_reach_clamps_smoothly_short_of_full_extension():
    T = 4000
    parts = [np.linspace(0.3, 0.5, 100), np.linspace(0.5, 0.56, T - 200), np.linspace(0.56, 2, 100)]
    dist = np.concatenate(parts)
    target = np.stack([dist, np.zeros(T), np.zeros(T)], 1)
    s = solve_two_bone(np.zeros((T, 3)), target, 0.28, 0.26, [0, -1, 0], pole_is_direction=True)
    reach = np.linalg.norm(s.wrist, axis=1)
    assert reach.max() < 0.54 * 0.999 + 1e-12
    assert np.all(np.diff(reach) >= -1e-12)  # monotone
    fine = slice(100, T - 100)
    slope = np.diff(reach[fine]) / np.diff(dist[fine])
    assert np.max(np.abs(np.diff(slope))) < 0.01  # no kink (C1)
    # elbow never straight: keeps a bend
    assert np.all(np.sum(s.upper_dir * s.lower_dir, axis=1) < 1 - 1e-6)
    assert not s.reached[-1] and s.reached[0]


def test_soft_reach_is_identity_below_start():
    d = np.linspace(0, 0.5, 20)
    np.testing.assert_array_equal(soft_reach(d, 0.54, 0.97, 0.999), d)


def _sweep_max_step(T):
    root = np.zeros((T, 3))
    target = np.tile([0.4, 0.0, 0.0], (T, 1))
    # the pole sweeps through the root-target line
    z = np.linspace(-0.1, 0.1, T)
    pole = np.stack([np.full(T, 0.2), np.zeros(T), z], 1)
    s = solve_two_bone(root, target, 0.28, 0.26, pole)
    return np.linalg.norm(np.diff(s.elbow, axis=0), axis=1).max()


def test_swivel_is_continuous_when_hint_crosses_the_arm_line():
    # Continuous: ten times finer sampling gives about ten times smaller steps (a flip would not shrink).
    coarse, fine = _sweep_max_step(300), _sweep_max_step(3000)
    assert fine < coarse / 5
    assert coarse < 0.05


def test_rotations_carry_the_rest_chain_onto_the_solution():
    root, target, pole = _arm(30)
    s = solve_two_bone(root, target, 0.28, 0.26, pole)
    ru, rl, rb = np.array([1.0, 0, 0]), np.array([1.0, 0, 0]), np.array([0, 0, -1.0])
    up, lo = s.rotations(ru, rl, rb)
    np.testing.assert_allclose(up.apply(ru), s.upper_dir, atol=1e-9)
    np.testing.assert_allclose(lo.apply(rl), s.lower_dir, atol=1e-9)
    # rest bend side maps onto the solved bend side
    assert np.all(np.sum(up.apply(rb) * s.bend_dir, 1) > 0)


def test_swing_is_minimal_and_handles_antiparallel():
    a = RNG.normal(size=(100, 3))
    b = RNG.normal(size=(100, 3))
    r = swing(a, b)
    au = a / np.linalg.norm(a, axis=1, keepdims=True)
    bu = b / np.linalg.norm(b, axis=1, keepdims=True)
    np.testing.assert_allclose(r.apply(au), bu, atol=1e-9)
    np.testing.assert_allclose(r.magnitude(), np.arccos(np.clip(np.sum(au * bu, 1), -1, 1)), atol=1e-7)
    r2 = swing([[1.0, 0, 0]], [[-1.0, 0, 0]])
    np.testing.assert_allclose(r2.apply([1.0, 0, 0]), [[-1, 0, 0]], atol=1e-9)


def _chain_skeleton():
    return Skeleton(
        names=("root", "a", "b", "c", "tip"),
        parents=np.array([-1, 0, 1, 2, 3]),
        offsets=np.array([[0, 1, 0], [0.1, 0, 0], [0.3, 0, 0], [0.25, 0, 0], [0.05, 0, 0]], float),
        rest_rotations=np.tile([0, 0, 0, 1.0], (5, 1)),
    )


def test_aim_chain_reference_directions_give_the_reference_back():
    sk = _chain_skeleton()
    T = 20
    local = Rotation.random(T * 5, random_state=3).as_quat().reshape(T, 5, 4)
    wq, wp = sk.fk(local)
    chain = [1, 2, 3]
    dirs = wp[:, [2, 3, 4]] - wp[:, [1, 2, 3]]
    new_local, _ = aim_chain(sk, chain, dirs, wq)
    same = np.abs(np.sum(new_local * local[:, chain], -1))
    np.testing.assert_allclose(same, 1.0, atol=1e-9)


def test_aim_chain_reaches_directions_and_keeps_twist():
    sk = _chain_skeleton()
    T = 20
    local = Rotation.random(T * 5, random_state=4).as_quat().reshape(T, 5, 4)
    wq, _ = sk.fk(local)
    chain = [1, 2, 3]
    dirs = RNG.normal(size=(T, 3, 3))
    new_local, new_world = aim_chain(sk, chain, dirs, wq)
    full = local.copy()
    full[:, chain] = new_local
    wq2, wp2 = sk.fk(full)
    got = wp2[:, [2, 3, 4]] - wp2[:, [1, 2, 3]]
    got /= np.linalg.norm(got, axis=-1, keepdims=True)
    np.testing.assert_allclose(got, dirs / np.linalg.norm(dirs, axis=-1, keepdims=True), atol=1e-9)
    np.testing.assert_allclose(np.abs(np.sum(wq2[:, chain] * new_world, -1)), 1.0, atol=1e-9)
    # the new world rotation differs from the reference by a pure swing (axis perpendicular to bone)
    ref = Rotation.from_quat(wq[:, chain].reshape(-1, 4))
    delta = Rotation.from_quat(new_world.reshape(-1, 4)) * ref.inv()
    d = got.reshape(-1, 3)
    assert np.max(np.abs(np.sum(delta.as_rotvec() * d, 1))) < 1e-9


def test_numpy_swing_matches_the_rotation_one():
    from converter.realize.frames import swing_q

    a = RNG.normal(size=(50, 3))
    b = RNG.normal(size=(50, 3))
    b[0] = a[0] * 2  # parallel: identity
    q = swing_q(a, b)
    r = swing(a, b)
    assert (Rotation.from_quat(q).inv() * r).magnitude().max() < 1e-9
