"""The hot-path quaternion kernels (converter/quat.py) agree with scipy's Rotation."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation, Slerp

from converter import quat

RNG = np.random.default_rng(7)
A = Rotation.random(500, random_state=1)
B = Rotation.random(500, random_state=2)


def same_rotation(q1: np.ndarray, q2: np.ndarray, atol: float = 1e-12) -> None:
    """Equal as rotations (q and -q are the same rotation)."""
    dot = np.abs(np.einsum("...i,...i->...", q1, q2))
    np.testing.assert_allclose(dot, 1.0, atol=atol)


def test_mul_inv_rotate():
    same_rotation(quat.quat_mul(A.as_quat(), B.as_quat()), (A * B).as_quat())
    same_rotation(quat.quat_inv(A.as_quat()), A.inv().as_quat())
    v = RNG.normal(size=(500, 3))
    np.testing.assert_allclose(quat.quat_rotate(A.as_quat(), v), A.apply(v), atol=1e-12)
    np.testing.assert_allclose(quat.cross(v, v[::-1]), np.cross(v, v[::-1]), atol=1e-12)


@pytest.mark.parametrize("scale", [1.0, 1e-9, 0.0])
def test_exp_log(scale):
    rv = (A.as_rotvec() * scale)
    same_rotation(quat.quat_exp(rv), Rotation.from_rotvec(rv).as_quat())
    np.testing.assert_allclose(quat.quat_log(Rotation.from_rotvec(rv).as_quat()), rv, atol=1e-12)


def test_rotvec_between_and_twist():
    np.testing.assert_allclose(quat.rotvec_between(A.as_quat(), B.as_quat()), (A.inv() * B).as_rotvec(),
                               atol=1e-9)
    axis = np.array([0.0, 1.0, 0.0])
    angles = RNG.uniform(-3.1, 3.1, 200)
    q = Rotation.from_rotvec(angles[:, None] * axis).as_quat()
    np.testing.assert_allclose(quat.twist_angle(q, axis), angles, atol=1e-12)


def test_slerp_matches_scipy_including_large_batches():
    w = RNG.uniform(0, 1, 500)
    want = np.array([Slerp([0, 1], Rotation.concatenate([A[i], B[i]]))(w[i]).as_quat() for i in range(50)])
    same_rotation(quat.slerp(A.as_quat()[:50], B.as_quat()[:50], w[:50]), want, atol=1e-10)
    big_a = np.tile(A.as_quat(), (40, 1))  # more than one CHUNK
    big_b = np.tile(B.as_quat(), (40, 1))
    out = quat.slerp(big_a, big_b, np.tile(w, 40))
    same_rotation(out[-500:], quat.slerp(A.as_quat(), B.as_quat(), w))
    np.testing.assert_allclose(np.linalg.norm(out, axis=1), 1.0, atol=1e-12)
