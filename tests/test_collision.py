"""Capsule geometry (converter/collision.py): closest points, overlaps, the way out of an overlap."""

import numpy as np

from converter.collision import Capsules, closest_points, contacts, near, separation

RNG = np.random.default_rng(5)


def _brute(p0, p1, q0, q1, n=201):
    s = np.linspace(0, 1, n)
    P = p0[:, None] + s[None, :, None] * (p1 - p0)[:, None]
    Q = q0[:, None] + s[None, :, None] * (q1 - q0)[:, None]
    d = np.linalg.norm(P[:, :, None] - Q[:, None, :], axis=-1)
    return d.reshape(len(p0), -1).min(axis=1)


def test_closest_points_match_a_brute_force_search():
    p0, p1, q0, q1 = (RNG.normal(size=(60, 3)) for _ in range(4))
    p1[:20] = p0[:20]  # points against segments, and two points
    q1[10:30] = q0[10:30]
    q1[30:40] = q0[30:40] + 2 * (p1[30:40] - p0[30:40])  # parallel segments
    _, _, cp, cq = closest_points(p0, p1, q0, q1)
    got = np.linalg.norm(cp - cq, axis=1)
    assert np.all(got <= _brute(p0, p1, q0, q1) + 1e-9)
    grid = (np.linalg.norm(p1 - p0, axis=1) + np.linalg.norm(q1 - q0, axis=1)) / 200  # the search's step
    assert np.all(got >= _brute(p0, p1, q0, q1) - grid)


def _one(a, b, r):
    return Capsules(np.array(a, float)[None, None], np.array(b, float)[None, None], np.array([r], float))


def test_overlap_depth_and_normal_of_two_capsules():
    A = _one([0, 0, 0], [1, 0, 0], 0.1)
    B = _one([0.5, 0.15, -1], [0.5, 0.15, 1], 0.1)  # crossing above A, 0.15 apart
    depth, normal = contacts(A, B).deepest()
    np.testing.assert_allclose(depth, [0.05], atol=1e-12)
    np.testing.assert_allclose(normal, [[0, -1, 0]], atol=1e-12)  # A leaves downwards
    far = _one([0.5, 3.0, -1], [0.5, 3.0, 1], 0.1)
    assert contacts(A, far).deepest()[0][0] == -np.inf  # not even near: no pair measured
    assert not near(A, far)[0]


def _hand(centre, fingers=4, spread=0.02, length=0.08, r=0.009):
    """A flat 'hand': parallel finger capsules along +y, side by side along x."""
    xs = centre[0] + spread * (np.arange(fingers) - (fingers - 1) / 2)
    a = np.stack([xs, np.full(fingers, centre[1]), np.full(fingers, centre[2])], 1)
    b = a + [0, length, 0]
    return Capsules(a[None], b[None], np.full(fingers, r), np.zeros(fingers, int))


def test_separation_clears_the_overlap_and_only_just():
    A, B = _hand([0.0, 0.0, 0.0]), _hand([0.03, 0.01, 0.005])  # fingers interleaved
    assert contacts(A, B).deepest()[0][0] > 0.005
    v = separation(A, B, tolerance=1e-4)
    after = contacts(A.shifted(v), B).deepest()[0][0]
    assert after <= 1e-4  # contact, no penetration
    assert after > -0.004  # and not flung apart: within a few mm of touching


def test_separation_within_a_plane_stays_in_it():
    A, B = _hand([0.0, 0.0, 0.0]), _hand([0.01, 0.0, 0.012])  # overlapping mostly front-to-back
    keep = np.array([[0.0, 0.0, 1.0]])  # no move along z (towards the body)
    v = separation(A, B, tolerance=1e-4, within=keep, way="away")
    assert abs(v[0, 2]) < 1e-9 and np.linalg.norm(v) > 0
    assert contacts(A.shifted(v), B).deepest()[0][0] <= 1e-4


def test_held_frames_are_solved_once_and_alike():
    A, B = _hand([0.0, 0.0, 0.0]), _hand([0.03, 0.01, 0.005])
    many = Capsules(np.repeat(A.a, 5, 0), np.repeat(A.b, 5, 0), A.radius, A.groups)
    other = Capsules(np.repeat(B.a, 5, 0), np.repeat(B.b, 5, 0), B.radius, B.groups)
    v = separation(many, other)
    np.testing.assert_allclose(v, np.repeat(v[:1], 5, 0))
