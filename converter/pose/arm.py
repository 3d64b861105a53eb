"""The signing arm from 2D (or 3D) shoulder, elbow and wrist points, on the avatar's bone lengths.

Image points are scaled into the avatar's world by its shoulder width (front view: x right = the
signer's left = +X, y down = -Y), relative to the shoulder midpoint. The wrist's 2D position is kept;
what 2D cannot say, its depth, is chosen with the elbow's swivel: for every frame a grid of wrist
depths and elbow swivels is scored (elbow's 2D distance from its landmark, hands in front of the
chest, no folding past reach), the best kept, smoothed over time (One Euro), and solved exactly by
the analytic two-bone IK (converter/ik.py). Where the file carries depth (world landmarks in metres
with a real z), it is used instead of the grid.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..ik import solve_two_bone
from ..skeleton import Skeleton
from .filter import one_euro, viterbi

REACH = 0.97  # fraction of the arm's length the wrist may be from the shoulder
FRONT = 0.12  # metres in front of the shoulder joint where the grid prefers the wrist (signing space)
_DEPTHS = np.linspace(-0.10, 0.45, 45)  # wrist depth candidates relative to the shoulder, metres
_SWIVELS = np.radians(np.arange(0.0, 360.0, 10.0))
DEPTH_SPEED = 0.4  # m/s of wrist depth change that costs as much as a poor elbow fit


ELBOW_MAX_FLEX = np.radians(150.0)  # between upper arm and forearm directions


def min_distance(L1: float, L2: float) -> float:
    """Shoulder-to-wrist distance of the most flexed elbow (law of cosines)."""
    inner = np.pi - ELBOW_MAX_FLEX
    return float(np.sqrt(L1 ** 2 + L2 ** 2 - 2 * L1 * L2 * np.cos(inner)))


@dataclass(frozen=True)
class ArmSolution:
    shoulder: np.ndarray  # (T, 3) world
    elbow: np.ndarray  # (T, 3)
    wrist: np.ndarray  # (T, 3)
    upper: np.ndarray  # (T, 4) world rotation of the upper arm (xyzw)
    lower: np.ndarray  # (T, 4) world rotation of the forearm


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-12)


def image_to_world(points: np.ndarray, origin_px: np.ndarray, metres_per_px: float,
                   origin_world: np.ndarray) -> np.ndarray:
    """Image points (T, ..., 2) -> world XY (T, ..., 2) in the front view, about an origin."""
    d = (points - origin_px) * metres_per_px
    return np.stack([d[..., 0], -d[..., 1]], axis=-1) + origin_world[:2]


def solve_arm(sk: Skeleton, side: str, elbow_xy: np.ndarray, wrist_xy: np.ndarray, elbow_weight: np.ndarray,
              fps: float, depth: tuple[np.ndarray, np.ndarray] | None = None) -> ArmSolution:
    """World rotations of one arm whose elbow and wrist should project on elbow_xy, wrist_xy (T, 2),
    world XY metres. `depth`: (elbow z, wrist z) in metres relative to the shoulder when known."""
    _, rest = sk.rest_world()
    S = rest[sk.role_index(side + "UpperArm")]
    E0, W0 = rest[sk.role_index(side + "LowerArm")], rest[sk.role_index(side + "Hand")]
    L1, L2 = float(np.linalg.norm(E0 - S)), float(np.linalg.norm(W0 - E0))
    T = len(wrist_xy)
    reach = REACH * (L1 + L2)
    planar = wrist_xy - S[:2]
    dist = np.linalg.norm(planar, axis=-1, keepdims=True)
    planar = np.where(dist > reach, planar * reach / np.maximum(dist, 1e-9), planar)  # out of reach
    if depth is not None:
        zw = depth[1]
        pole = np.concatenate([elbow_xy, S[2] + depth[0][:, None]], axis=1)
    else:
        zw, pole = _choose_depth(S, L1, L2, planar, elbow_xy - S[:2], elbow_weight, fps)
        zw = one_euro(zw, fps, min_cutoff=1.0, beta=0.3)
        pole = one_euro(pole, fps, min_cutoff=1.0, beta=0.3) + S
    radial = np.sqrt(np.maximum(reach ** 2 - np.sum(planar ** 2, axis=-1), 0.0))
    zw = np.clip(zw, -radial, radial)
    # nor closer than the elbow's largest flexion allows: then the wrist goes forwards, not through
    near = np.sqrt(np.maximum(min_distance(L1, L2) ** 2 - np.sum(planar ** 2, axis=-1), 0.0))
    zw = np.where(np.abs(zw) < near, np.where(zw < 0, -near, near), zw)
    wrist = np.concatenate([S[:2] + planar, S[2] + zw[:, None]], axis=1)
    sol = solve_two_bone(np.broadcast_to(S, (T, 3)), wrist, L1, L2, pole, fallback_pole=(0.0, -1.0, -0.3))
    bend = _unit(np.cross(np.cross(E0 - S, W0 - E0), E0 - S)) if np.linalg.norm(
        np.cross(E0 - S, W0 - E0)) > 1e-6 else np.array([0.0, 0.0, -1.0])
    # the rest elbow bends away from where the forearm points: rest bend direction is -that
    up, lo = sol.rotations(E0 - S, W0 - E0, -bend if np.dot(-bend, W0 - S) < 0 else bend)
    return ArmSolution(np.broadcast_to(S, (T, 3)).copy(), sol.elbow, sol.wrist, up.as_quat(), lo.as_quat())


def _choose_depth(S: np.ndarray, L1: float, L2: float, wrist_planar: np.ndarray, elbow_planar: np.ndarray,
                  elbow_weight: np.ndarray, fps: float) -> tuple[np.ndarray, np.ndarray]:
    """Per frame, the wrist depth and elbow position (relative to the shoulder): the best swivel per
    candidate depth, and the depths chosen together over the clip (Viterbi, a price on depth speed)."""
    T = len(wrist_planar)
    Z = _DEPTHS
    W = np.concatenate([np.broadcast_to(wrist_planar[:, None], (T, len(Z), 2)),
                        np.broadcast_to(Z[None, :, None], (T, len(Z), 1))], axis=-1)  # (T, Z, 3)
    d = np.linalg.norm(W, axis=-1)
    ok = (d < REACH * (L1 + L2)) & (d > min_distance(L1, L2))
    dc = np.clip(d, 1e-6, REACH * (L1 + L2))
    axis = W / dc[..., None]
    a = (L1 ** 2 - L2 ** 2 + dc ** 2) / (2 * dc)  # distance along the axis to the elbow circle's centre
    r = np.sqrt(np.maximum(L1 ** 2 - a ** 2, 0.0))
    ref = np.where(np.abs(axis[..., 1:2]) < 0.9, np.array([0.0, 1.0, 0.0]), np.array([1.0, 0.0, 0.0]))
    u = _unit(np.cross(axis, ref))
    v = np.cross(axis, u)
    c, s = np.cos(_SWIVELS), np.sin(_SWIVELS)
    E = (a[..., None, None] * axis[..., None, :] + r[..., None, None]
         * (c[:, None] * u[..., None, :] + s[:, None] * v[..., None, :]))  # (T, Z, A, 3)
    err = np.sum((E[..., :2] - elbow_planar[:, None, None]) ** 2, axis=-1) / (L1 ** 2)
    cost = elbow_weight[:, None, None] * err
    cost = cost + 0.5 * ((Z[None, :, None] - FRONT) / 0.3) ** 2  # signing space is in front
    cost = cost + 2.0 * np.maximum(E[..., 1] - 0.05, 0.0) / L1  # elbows rarely rise above the shoulder
    cost = cost + 4.0 * np.maximum(-E[..., 2] - 0.15, 0.0) / L1  # nor go far behind the back
    cost = np.where(ok[..., None], cost, 1e6)
    ai = cost.argmin(2)  # (T, Z) best swivel per depth
    best = np.take_along_axis(cost, ai[..., None], 2)[..., 0]
    speed = (Z[:, None] - Z[None, :]) * fps  # m/s between depth candidates
    zi = viterbi(best, (speed / DEPTH_SPEED) ** 2)
    idx = np.arange(T)
    return Z[zi], E[idx, zi, ai[idx, zi]]
