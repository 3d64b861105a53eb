"""Batched quaternion arithmetic on plain xyzw arrays (..., 4), the scipy convention.

The hot paths (realisation, BVH import) use these instead of building `Rotation` objects, whose
per-call overhead dominates small batches; `Rotation` stays the tool everywhere else.
"""

from __future__ import annotations

import numpy as np


def norm(v: np.ndarray) -> np.ndarray:
    """Lengths (..., 1) of vectors (..., n), kept as a trailing axis for broadcasting."""
    return np.sqrt(np.einsum("...i,...i->...", v, v))[..., None]


def quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Batched Hamilton product of xyzw arrays (..., 4): the rotation a * b."""
    ax, ay, az, aw = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    bx, by, bz, bw = b[..., 0], b[..., 1], b[..., 2], b[..., 3]
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = aw * bx + ax * bw + ay * bz - az * by
    out[..., 1] = aw * by - ax * bz + ay * bw + az * bx
    out[..., 2] = aw * bz + ax * by - ay * bx + az * bw
    out[..., 3] = aw * bw - ax * bx - ay * by - az * bz
    return out


def quat_rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Vectors v (..., 3) rotated by unit quaternions q (..., 4): v + 2 w (u x v) + 2 u x (u x v)."""
    u = q[..., :3]
    t = 2.0 * cross(u, v)
    return v + q[..., 3:4] * t + cross(u, t)


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """np.cross for (..., 3) arrays without its axis shuffling (it dominates small batched calls)."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def quat_inv(a: np.ndarray) -> np.ndarray:
    out = np.array(a, dtype=float, copy=True)
    out[..., :3] *= -1
    return out


def quat_exp(v: np.ndarray) -> np.ndarray:
    """Rotation vectors (..., 3) -> unit quaternions xyzw (..., 4)."""
    angle = norm(v)
    half = 0.5 * angle
    # sin(half)/angle with its limit 1/2 at zero
    k = np.where(angle > 1e-12, np.sin(half) / np.maximum(angle, 1e-300), 0.5 - angle**2 / 48)
    return np.concatenate([v * k, np.cos(half)], axis=-1)


def quat_log(q: np.ndarray) -> np.ndarray:
    """Unit quaternions xyzw (..., 4) -> rotation vectors (..., 3), shortest way (angle <= pi)."""
    q = np.where(q[..., 3:4] < 0, -q, q)
    s = norm(q[..., :3])
    angle = 2 * np.arctan2(s, q[..., 3:4])
    k = np.where(s > 1e-12, angle / np.maximum(s, 1e-300), 2.0)
    return q[..., :3] * k


def rotvec_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Rotation vectors (..., 3) of a^-1 b: the turn from a to b, in a's own (body) frame."""
    return quat_log(quat_mul(quat_inv(a), b))


def twist_angle(q: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """Signed angle (radians, in [-pi, pi)) of the twist of quaternions (T, 4) about a unit axis (3,)."""
    t = 2.0 * np.arctan2(q[:, :3] @ axis, q[:, 3])
    return (t + np.pi) % (2 * np.pi) - np.pi


CHUNK = 16384  # quaternions per block: big batches stay in cache instead of streaming through memory


def slerp(a: np.ndarray, b: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Elementwise slerp of unit xyzw arrays (..., 4) by weights w (broadcast to (...,)), the short way:
    (sin((1 - w) t) a + sin(w t) b) / sin t, with t the angle between a and b (lerp when tiny)."""
    a, b = np.broadcast_arrays(a, b)
    shape = a.shape
    w = np.broadcast_to(np.asarray(w, float), shape[:-1]).reshape(-1)
    a, b = a.reshape(-1, 4), b.reshape(-1, 4)
    if len(a) <= CHUNK:
        return _slerp(a, b, w).reshape(shape)
    out = np.empty((len(a), 4))
    for s in range(0, len(a), CHUNK):
        out[s : s + CHUNK] = _slerp(a[s : s + CHUNK], b[s : s + CHUNK], w[s : s + CHUNK])
    return out.reshape(shape)


def _slerp(a: np.ndarray, b: np.ndarray, w: np.ndarray) -> np.ndarray:
    d = np.einsum("ij,ij->i", a, b)
    b = np.where(d[:, None] < 0, -b, b)
    d = np.minimum(np.abs(d), 1.0)
    t = np.arccos(d)
    s = np.sin(t)
    small = s < 1e-6
    safe = np.where(small, 1.0, s)
    ka = np.where(small, 1 - w, np.sin((1 - w) * t) / safe)
    kb = np.where(small, w, np.sin(w * t) / safe)
    # (the lerp branch, for angles below 1e-6 rad, is unit to within 1e-12)
    return ka[:, None] * a + kb[:, None] * b
