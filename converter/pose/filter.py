"""Cleaning tracked landmarks: filling lost frames from their neighbours, and the One Euro filter.

Both are vectorised over channels; the filter runs along time (a recursion, one step per frame).
"""

from __future__ import annotations

import numpy as np


def fill_gaps(values: np.ndarray, known: np.ndarray) -> np.ndarray:
    """values (T, ...) with known (T,) bool: unknown frames linearly interpolated between the nearest
    known ones, held at the ends. Needs at least one known frame."""
    T = values.shape[0]
    t = np.arange(T)
    k = np.flatnonzero(known)
    if k.size == T:
        return values.copy()
    flat = values.reshape(T, -1)
    out = np.empty_like(flat)
    for c in range(flat.shape[1]):  # channels of one component: small (21 x 2 at most per call)
        out[:, c] = np.interp(t, k, flat[k, c])
    return out.reshape(values.shape)


def _alpha(cutoff: np.ndarray, fps: float) -> np.ndarray:
    tau = 1.0 / (2 * np.pi * cutoff)
    return 1.0 / (1.0 + tau * fps)


def one_euro(x: np.ndarray, fps: float, min_cutoff: float = 1.5, beta: float = 0.3,
             d_cutoff: float = 1.0) -> np.ndarray:
    """The One Euro filter (Casiez, Roussel and Vogel, CHI 2012) along axis 0 of x (T, ...): a low
    pass whose cutoff rises with speed (min_cutoff + beta * |dx/dt|, Hz), so still poses lose their
    jitter while fast movements keep their timing. Run forwards, then backwards, and averaged: no lag."""
    def run(seq: np.ndarray) -> np.ndarray:
        out = np.empty_like(seq)
        prev = seq[0]
        dprev = np.zeros_like(seq[0])
        out[0] = prev
        for t in range(1, len(seq)):
            dx = (seq[t] - prev) * fps
            dprev = dprev + _alpha(np.asarray(d_cutoff), fps) * (dx - dprev)
            a = _alpha(min_cutoff + beta * np.abs(dprev), fps)
            prev = prev + a * (seq[t] - prev)
            out[t] = prev
        return out

    x = np.asarray(x, float)
    if len(x) < 3:
        return x.copy()
    # Odd reflection at both ends (as filtfilt pads), so the first and last frames are filtered too.
    n = min(len(x) - 1, 10)
    padded = np.concatenate([2 * x[:1] - x[n:0:-1], x, 2 * x[-1:] - x[-2:-n - 2:-1]])
    both = 0.5 * (run(padded) + run(padded[::-1])[::-1])
    return both[n:n + len(x)]


def median3(x: np.ndarray) -> np.ndarray:
    """Three-frame running median along axis 0: removes one-frame spikes (a fit that
    flipped to another solution for a single frame) without smoothing real movement."""
    x = np.asarray(x, float)
    if len(x) < 3:
        return x.copy()
    padded = np.concatenate([2 * x[:1] - x[1:2], x, 2 * x[-1:] - x[-2:-1]])  # odd reflection
    return np.median(np.stack([padded[:-2], padded[1:-1], padded[2:]]), axis=0)


def rate_limit(x: np.ndarray, fps: float, max_rate: float) -> np.ndarray:
    """x (T, ...) changed by at most max_rate per second per channel: the mean of a forwards and a
    backwards rate-limited pass (each bounded, so their mean is too; no lag in either direction)."""
    x = np.asarray(x, float)
    step = max_rate / fps

    def run(seq: np.ndarray) -> np.ndarray:
        out = np.empty_like(seq)
        out[0] = seq[0]
        for t in range(1, len(seq)):
            out[t] = out[t - 1] + np.clip(seq[t] - out[t - 1], -step, step)
        return out

    return 0.5 * (run(x) + run(x[::-1])[::-1]) if len(x) > 1 else x.copy()


def rate_limit_rotation(q: np.ndarray, fps: float, max_rate: float) -> np.ndarray:
    """Unit quaternions q (T, 4) turned by at most max_rate rad/s between frames: each step of a
    forwards and a backwards pass is cut to that angle (about the step's own axis), and the two
    passes averaged (the normalised mean of two rotations each within the bound of its neighbour)."""
    from ..quat import quat_exp, quat_inv, quat_log, quat_mul

    q = np.asarray(q, float)
    step = max_rate / fps

    def run(seq: np.ndarray) -> np.ndarray:
        out = np.empty_like(seq)
        out[0] = seq[0]
        for t in range(1, len(seq)):
            v = quat_log(quat_mul(quat_inv(out[t - 1]), seq[t]))
            angle = np.linalg.norm(v)
            out[t] = quat_mul(out[t - 1], quat_exp(v * min(1.0, step / max(angle, 1e-12))))
        return out

    if len(q) < 2:
        return q.copy()
    a, b = run(q), run(q[::-1])[::-1]
    b = np.where(np.sum(a * b, axis=-1, keepdims=True) < 0, -b, b)
    mean = a + b
    return mean / np.linalg.norm(mean, axis=-1, keepdims=True)


def viterbi(unary: np.ndarray, pairwise: np.ndarray) -> np.ndarray:
    """The state per frame (T,) minimising sum of unary[t, state] (T, K) plus pairwise[t, prev, cur]
    between consecutive frames ((T-1, K, K), or (K, K) for every step): dynamic programming."""
    T, K = unary.shape
    pair = np.broadcast_to(pairwise, (max(T - 1, 0), K, K))
    acc = unary[0].copy()
    back = np.zeros((T, K), dtype=int)
    for t in range(1, T):  # a K x K table per frame: the only loop over frames, over scalars
        tot = acc[:, None] + pair[t - 1]
        back[t] = tot.argmin(0)
        acc = tot.min(0) + unary[t]
    path = np.zeros(T, dtype=int)
    path[-1] = int(acc.argmin())
    for t in range(T - 1, 0, -1):
        path[t - 1] = back[t, path[t]]
    return path
