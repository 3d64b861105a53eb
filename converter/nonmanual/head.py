"""Head movements: nods and shakes as oscillations layered on the recorded head, and turning the
head and neck together by a rotation given in the head's frame.

A shake turns the head about its own vertical axis, yaw(t) = e(t) A sin(2 pi f (t - t0)); a nod
dips it about its own left-right axis, pitch(t) = e(t) A (1 - cos(2 pi f (t - t0))) / 2 (down
from the recorded head and back, A at the bottom); e is the span's envelope and t0 the start of
its rise, so both start and end at rest with zero velocity. Most of the head's axial rotation
happens between the skull and the first two vertebrae, so the neck joint takes NECK_SHARE of a
turn and the head the rest.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..quat import quat_exp, quat_inv, quat_log, quat_mul
from ..realize.pose import Pose
from ..realize.rig import Rig
from .spans import RAMP, Envelope, Span

NECK_SHARE = 0.35
UP = np.array([0.0, 1.0, 0.0])  # the head's rest-aligned axes: +Y up, +X the signer's left
LEFT = np.array([1.0, 0.0, 0.0])


def oscillation(spans: Sequence[Span], envelopes: Sequence[Envelope], times: np.ndarray) -> np.ndarray:
    """Rotation vectors (T, 3) in the head's rest-aligned frame: the sum of the spans' nods/shakes."""
    out = np.zeros((len(times), 3))
    for span, e in zip(spans, envelopes, strict=True):
        kind, amplitude, rate = span.value
        phase = 2 * np.pi * rate * (times[e.at] - (span.start - RAMP))
        if kind == "shake":
            out[e.at] += (e.weight * amplitude * np.sin(phase))[:, None] * UP
        else:  # nod: chin down = rotation about the signer's left axis, positive
            out[e.at] += (e.weight * amplitude * 0.5 * (1 - np.cos(phase)))[:, None] * LEFT
    return out


def turn_head(pose: Pose, rig: Rig, delta: np.ndarray) -> None:
    """Turn the head by `delta` (T, 4), a rotation in its own rest-aligned frame, the neck taking
    NECK_SHARE of it: the head's world rotation becomes W delta exactly."""
    chain = rig.neck_chain
    head = chain[-1]
    w_head = pose.world_quat(head)
    g = quat_mul(quat_mul(w_head, delta), quat_inv(w_head))  # the same turn in world axes
    shares = (NECK_SHARE, 1.0) if len(chain) == 2 else (1.0,)
    log_g = quat_log(g)
    worlds = [quat_mul(quat_exp(log_g * s), pose.world_quat(j)) for j, s in zip(chain, shares, strict=True)]
    pose.set_world_chain_q(chain, worlds)
