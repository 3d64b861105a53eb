"""Measuring transitions: the jump in angular velocity where a row's clip meets the gap around it."""

from __future__ import annotations

import numpy as np

from ..quat import rotvec_between


def angular_velocity(rotations: np.ndarray, fps: float) -> np.ndarray:
    """(T - 1, J, 3) per-second local angular velocity between consecutive frames (body frame)."""
    return rotvec_between(rotations[:-1], rotations[1:]) * fps


def velocity_jumps(rotations: np.ndarray, fps: float, joins: list[int]) -> np.ndarray:
    """For each join frame k (a clip's last or first frame next to a transition), the change of angular
    velocity across it: the norm over all joints of w[k] - w[k-1] (rad/s), w[k] being the step k -> k+1."""
    w = angular_velocity(rotations, fps)
    out = []
    for k in joins:
        if 1 <= k < len(w):
            out.append(float(np.sqrt(np.sum((w[k] - w[k - 1]) ** 2))))
    return np.asarray(out)


def join_frames(spans: list[tuple[int, int]]) -> list[int]:
    """Join frames of consecutive row spans (first, last) separated by a gap of at least one frame."""
    joins = []
    for (_, end), (start, _) in zip(spans[:-1], spans[1:], strict=True):
        if start - end > 1:
            joins += [end, start]
    return joins
