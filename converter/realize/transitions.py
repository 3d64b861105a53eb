"""Transitions: filling the gap between two rows smoothly, velocity-continuous at both ends.

Each side is extrapolated from its end with its own velocity, decaying (time constant tau) so it
never runs away: `A(t) = qA exp(wA tau (1 - e^(-t/tau)))`, and likewise `B` backwards from the next
row's start. The gap is the slerp from A(t) to B(t) by the quintic minimum-jerk weight
`w(u) = 10u^3 - 15u^4 + 6u^5` (w' = w'' = 0 at both ends). At the gap's ends the blend is exactly the
neighbouring clip and its velocity, so angular velocity is continuous across both joins (upstream
eases every Euler channel to zero velocity instead: the "disruption of flow").
Root translation and face weights follow the same scheme, linearly.
"""

from __future__ import annotations

import numpy as np

from .frames import quat_exp, quat_inv, quat_log, quat_mul, slerp

MAX_TAU = 0.08  # s: how long an end velocity carries into the gap at most


def end_velocity(values: np.ndarray, fps: float, at_start: bool) -> np.ndarray:
    """Per-second body-frame angular velocity (J, 3) of rotations (n, J, 4) at one end."""
    if len(values) < 2:
        return np.zeros(values.shape[1:-1] + (3,))
    a, b = (values[0], values[1]) if at_start else (values[-2], values[-1])
    return quat_log(quat_mul(quat_inv(a), b)) * fps


def linear_velocity(values: np.ndarray, fps: float, at_start: bool) -> np.ndarray:
    if len(values) < 2:
        return np.zeros(values.shape[1:])
    return (values[1] - values[0]) * fps if at_start else (values[-1] - values[-2]) * fps


def minimum_jerk(u: np.ndarray) -> np.ndarray:
    return u**3 * (10 - 15 * u + 6 * u * u)


def _decay(t: np.ndarray, tau: float) -> np.ndarray:
    """tau (1 - e^(-t/tau)): slope 1 at 0, bounded by tau."""
    return tau * -np.expm1(-t / tau)


def fill_gap(
    qa: np.ndarray, wa: np.ndarray, qb: np.ndarray, wb: np.ndarray, frames: int, fps: float
) -> np.ndarray:
    """Rotations (frames, J, 4) strictly between an end pose qa (J, 4) with velocity wa (J, 3) and a
    start pose qb with velocity wb, `frames + 1` frame steps apart."""
    h = (frames + 1) / fps
    t = np.arange(1, frames + 1) / fps
    tau = min(MAX_TAU, h / 4)
    ea = _decay(t, tau)[:, None, None]
    eb = _decay(h - t, tau)[:, None, None]
    a = quat_mul(qa[None], quat_exp(wa[None] * ea))
    b = quat_mul(qb[None], quat_exp(-wb[None] * eb))
    w = np.broadcast_to(minimum_jerk(t / h)[:, None], a.shape[:2])
    return slerp(a, b, w)


def fill_gap_linear(
    va: np.ndarray, da: np.ndarray, vb: np.ndarray, db: np.ndarray, frames: int, fps: float
) -> np.ndarray:
    """The same for vectors (root translation, face weights): (frames, ...) strictly inside the gap."""
    h = (frames + 1) / fps
    t = np.arange(1, frames + 1) / fps
    tau = min(MAX_TAU, h / 4)
    shape = (frames,) + (1,) * va.ndim
    a = va[None] + da[None] * _decay(t, tau).reshape(shape)
    b = vb[None] - db[None] * _decay(h - t, tau).reshape(shape)
    w = minimum_jerk(t / h).reshape(shape)
    return a * (1 - w) + b * w
