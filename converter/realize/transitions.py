"""Transitions: filling the gap between two rows smoothly, velocity-continuous at both ends.

Each side of the gap is carried on from its clip's end with that end's own angular velocity w,
along `A(t) = qA exp(w f(t))` with `f(t) = t exp(-(t/tau)^2 / 2)`: f' = 1 and f'' = 0 at t = 0,
and f dies out after a few tau, so a fast end decelerates smoothly instead of running away (and
never swings further than 0.61 w tau). The next clip is carried back from its start the same way.
The gap is the slerp from A(t) to B(t) by the minimum-jerk weight `w(u) = 10u^3 - 15u^4 + 6u^5`
(w' = w'' = 0 at both ends): at each end the motion is exactly the clip's pose and velocity, with no
step in acceleration either. Upstream instead eases every Euler channel to zero velocity at both
ends: the "disruption of flow" of the paper's study. The clips' end accelerations are not carried:
the recorded clips oscillate frame to frame, and extrapolating their accelerations overshoots.
Root translation and face weights follow the same scheme, linearly.
"""

from __future__ import annotations

import numpy as np

from .frames import quat_exp, quat_inv, quat_log, quat_mul, slerp

TAU_FRACTION = 0.4  # an end's velocity carries over this fraction of the gap ...
MAX_TAU = 0.15  # s ... and at most this long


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


def carry(t: np.ndarray, tau: float) -> np.ndarray:
    """f(t) = t exp(-(t/tau)^2 / 2): slope 1 and no curvature at 0, fading after a few tau."""
    return t * np.exp(-0.5 * (t / tau) ** 2)


def _grid(frames: int, fps: float) -> tuple[np.ndarray, float, float]:
    h = (frames + 1) / fps
    return np.arange(1, frames + 1) / fps, h, min(TAU_FRACTION * h, MAX_TAU)


def fill_gap(before: np.ndarray, after: np.ndarray, frames: int, fps: float) -> np.ndarray:
    """Rotations (frames, J, 4) strictly between the clip `before` (n, J, 4), ending at frame e, and
    the clip `after`, starting at frame e + frames + 1."""
    t, h, tau = _grid(frames, fps)
    out = np.empty((frames,) + before.shape[1:])
    out[:] = before[-1]
    wa, wb = end_velocity(before, fps, False), end_velocity(after, fps, True)
    # Only joints that move at either end or differ between the ends need a curve.
    live = np.flatnonzero(np.any(wa != 0, axis=-1) | np.any(wb != 0, axis=-1)
                          | np.any(before[-1] != after[0], axis=-1))
    if len(live):
        qa, qb, wa, wb = before[-1][live], after[0][live], wa[live], wb[live]
        a = quat_mul(qa[None], quat_exp(wa[None] * carry(t, tau)[:, None, None]))
        b = quat_mul(qb[None], quat_exp(-wb[None] * carry(h - t, tau)[:, None, None]))
        out[:, live] = slerp(a, b, np.broadcast_to(minimum_jerk(t / h)[:, None], a.shape[:2]))
    return out


def fill_gap_linear(before: np.ndarray, after: np.ndarray, frames: int, fps: float) -> np.ndarray:
    """The same for vectors (root translation, face weights): (frames, ...) strictly inside the gap."""
    t, h, tau = _grid(frames, fps)
    shape = (frames,) + (1,) * (before.ndim - 1)
    va, vb = linear_velocity(before, fps, False), linear_velocity(after, fps, True)
    a = before[-1][None] + va[None] * carry(t, tau).reshape(shape)
    b = after[0][None] - vb[None] * carry(h - t, tau).reshape(shape)
    w = minimum_jerk(t / h).reshape(shape)
    return a * (1 - w) + b * w
