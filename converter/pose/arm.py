"""The signing arm from 2D (or 3D) shoulder, elbow and wrist points, on the avatar's bone lengths.

Image points are scaled into the avatar's world by its shoulder width (front view: x right = the
signer's left = +X, y down = -Y), relative to the shoulder midpoint. The wrist's 2D position is kept;
what 2D cannot say, its depth and the elbow's swivel about the shoulder-wrist axis, is chosen on a
grid: per frame, wrist depths x swivels (measured from the natural elbow of converter/realize/arm.py:
down, out and a little back) are scored by the elbow's 2D distance from its landmark, hands in front
of the chest, elbows below the shoulder and never behind the back plane (converter/realize/body.py),
no folding past ELBOW_MAX_FLEX; the path through the grid is chosen over the whole clip (Viterbi, a
price on depth speed and on swivel speed), so the elbow never flips between its two 2D-alike places
(in front of and behind the shoulder-wrist line). It is smoothed (One Euro) and solved by the
swivel-aware two-bone IK (converter/ik.py, `solve_two_bone_swivel`), which keeps the elbow in front
of the back plane exactly. Where the file carries depth (world landmarks in metres with a real z),
it is used instead of the grid, under the same back-plane limit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..ik import HalfSpace, natural_bend, solve_two_bone_swivel
from ..skeleton import Skeleton
from .filter import one_euro

REACH = 0.97  # fraction of the arm's length the wrist may be from the shoulder
FRONT = 0.12  # metres in front of the shoulder joint where the grid prefers the wrist (signing space)
_DEPTHS = np.linspace(-0.10, 0.45, 45)  # wrist depth candidates relative to the shoulder, metres
_SWIVELS = np.radians(np.arange(-180.0, 180.0, 10.0))  # from the natural swivel
DEPTH_SPEED = 0.4  # m/s of wrist depth change that costs as much as a poor elbow fit
# rad/s of swivel change that costs as much: at 30 fps a 10 deg step costs 0.07, a 40 deg jump (to
# the elbow's mirror place in 2D) 1.1, more than a poor elbow fit does (its weight is the confidence)
SWIVEL_SPEED = 20.0
ELBOW_CLEARANCE = 0.02  # m: the grid's price for an elbow starts this far in front of the back plane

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


@dataclass(frozen=True)
class ArmFrame:
    """What the solver knows of the avatar's body at rest for one arm: shoulder, bone lengths, the
    back plane (a point and its backward unit normal) and the natural elbow's pole direction."""

    shoulder: np.ndarray
    upper_length: float
    lower_length: float
    back_point: np.ndarray
    back_normal: np.ndarray
    pole: np.ndarray
    fallback: np.ndarray

    @classmethod
    def of(cls, sk: Skeleton, side: str) -> ArmFrame:
        from ..realize.arm import NATURAL_BACK, NATURAL_OUT
        from ..realize.pose import Pose
        from ..realize.rig import Rig

        rig = Rig(sk)
        _, rest = sk.rest_world()
        S = rest[sk.role_index(side + "UpperArm")]
        E0, W0 = rest[sk.role_index(side + "LowerArm")], rest[sk.role_index(side + "Hand")]
        pose = Pose(sk, sk.rest_pose(1), sk.offsets[0][None])
        plane = rig.body.back_plane(pose)
        axes = rig.body.axes(pose)
        if plane is None or axes is None:  # no chest: the world's back, the shoulders' plane
            point, normal = S + np.array([0.0, 0.0, -0.085]), np.array([0.0, 0.0, -1.0])
            down, back, left = np.array([0.0, -1.0, 0.0]), normal, np.array([1.0, 0.0, 0.0])
        else:
            point, normal = plane[0][0], plane[1][0]
            down, left, back = -axes[0][0], axes[1][0], axes[2][0]
        out = left if side == "left" else -left
        return cls(S, float(np.linalg.norm(E0 - S)), float(np.linalg.norm(W0 - E0)), point, normal,
                   down + NATURAL_OUT * out + NATURAL_BACK * back, back)

    def depth(self, p: np.ndarray) -> np.ndarray:
        """How far world points (..., 3) lie behind the back plane (m; < 0: in front)."""
        return np.sum((p - self.back_point) * self.back_normal, axis=-1)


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
    frame = ArmFrame.of(sk, side)
    _, rest = sk.rest_world()
    S = frame.shoulder
    E0, W0 = rest[sk.role_index(side + "LowerArm")], rest[sk.role_index(side + "Hand")]
    L1, L2 = frame.upper_length, frame.lower_length
    T = len(wrist_xy)
    reach = REACH * (L1 + L2)
    planar = wrist_xy - S[:2]
    dist = np.linalg.norm(planar, axis=-1, keepdims=True)
    planar = np.where(dist > reach, planar * reach / np.maximum(dist, 1e-9), planar)  # out of reach
    if depth is not None:
        zw = depth[1]
        pole = np.concatenate([elbow_xy, S[2] + depth[0][:, None]], axis=1)
    else:
        zw, pole = _choose_depth(frame, planar, elbow_xy - S[:2], elbow_weight, fps)
        zw = one_euro(zw, fps, min_cutoff=1.0, beta=0.3)
        pole = one_euro(pole, fps, min_cutoff=1.0, beta=0.3) + S
    radial = np.sqrt(np.maximum(reach ** 2 - np.sum(planar ** 2, axis=-1), 0.0))
    zw = np.clip(zw, -radial, radial)
    # nor closer than the elbow's largest flexion allows: then the wrist goes forwards, not through
    near = np.sqrt(np.maximum(min_distance(L1, L2) ** 2 - np.sum(planar ** 2, axis=-1), 0.0))
    zw = np.where(np.abs(zw) < near, np.where(zw < 0, -near, near), zw)
    wrist = np.concatenate([S[:2] + planar, S[2] + zw[:, None]], axis=1)
    root = np.broadcast_to(S, (T, 3))
    # the chosen elbow, kept exactly, except that it never passes the back plane while the wrist is
    # in front of it (the plane's own soft edge, HalfSpace.soft)
    keep_out = HalfSpace(frame.back_point, frame.back_normal, np.maximum(frame.depth(wrist), 0.0))
    sol = solve_two_bone_swivel(root, wrist, L1, L2, recorded_elbow=pole, recorded_wrist=wrist,
                                pole=frame.pole, fallback_pole=frame.fallback, keep_out=keep_out,
                                soft_start=0.97, max_extension=0.999)
    bend = _unit(np.cross(np.cross(E0 - S, W0 - E0), E0 - S)) if np.linalg.norm(
        np.cross(E0 - S, W0 - E0)) > 1e-6 else np.array([0.0, 0.0, -1.0])
    # the rest elbow bends away from where the forearm points: rest bend direction is -that
    up, lo = sol.rotations(E0 - S, W0 - E0, -bend if np.dot(-bend, W0 - S) < 0 else bend)
    return ArmSolution(root.copy(), sol.elbow, sol.wrist, up.as_quat(), lo.as_quat())


def _choose_depth(frame: ArmFrame, wrist_planar: np.ndarray, elbow_planar: np.ndarray,
                  elbow_weight: np.ndarray, fps: float) -> tuple[np.ndarray, np.ndarray]:
    """Per frame, the wrist depth and elbow position (relative to the shoulder), chosen together over
    the clip on the grid of depths x swivels (Viterbi, prices on depth and swivel speed)."""
    S, L1, L2 = frame.shoulder, frame.upper_length, frame.lower_length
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
    # swivel 0 is the natural elbow (continuous in the axis, unlike any fixed reference)
    u = natural_bend(np.zeros((T * len(Z), 3)), axis.reshape(-1, 3), frame.pole, frame.fallback)
    u = u.reshape(T, len(Z), 3)
    v = np.cross(axis, u)
    c, s = np.cos(_SWIVELS), np.sin(_SWIVELS)
    E = (a[..., None, None] * axis[..., None, :] + r[..., None, None]
         * (c[:, None] * u[..., None, :] + s[:, None] * v[..., None, :]))  # (T, Z, A, 3)
    err = np.sum((E[..., :2] - elbow_planar[:, None, None]) ** 2, axis=-1) / (L1 ** 2)
    cost = elbow_weight[:, None, None] * err
    cost = cost + 0.5 * ((Z[None, :, None] - FRONT) / 0.3) ** 2  # signing space is in front
    cost = cost + 2.0 * np.maximum(E[..., 1] - 0.05, 0.0) / L1  # elbows rarely rise above the shoulder
    behind = frame.depth(S + E)  # the elbow behind the back plane: priced from near it, never beyond
    cost = cost + 4.0 * np.maximum(behind + ELBOW_CLEARANCE, 0.0) / L1
    wrist_front = frame.depth(S + W) < 0
    cost = np.where(ok[..., None] & ~(wrist_front[..., None] & (behind > 0)), cost, 1e6)
    zi, ai = _viterbi_grid(cost, fps)
    idx = np.arange(T)
    return Z[zi], E[idx, zi, ai]


def _viterbi_grid(cost: np.ndarray, fps: float) -> tuple[np.ndarray, np.ndarray]:
    """The path (depth index, swivel index) per frame minimising cost (T, Z, A) plus the prices on
    depth speed and (circular) swivel speed between frames. The two prices are separable, so each
    step is two small min-plus products instead of one over all state pairs."""
    T, nz, na = cost.shape
    pz = (((_DEPTHS[:, None] - _DEPTHS[None, :]) * fps) / DEPTH_SPEED) ** 2  # (from, to)
    step = np.abs(_SWIVELS[:, None] - _SWIVELS[None, :])
    step = np.minimum(step, 2 * np.pi - step)
    pa = ((step * fps) / SWIVEL_SPEED) ** 2
    acc = cost[0].copy()
    back_a = np.zeros((T, nz, na), dtype=np.int64)  # best previous swivel per (previous depth, swivel)
    back_z = np.zeros((T, nz, na), dtype=np.int64)  # best previous depth per (depth, swivel)
    for t in range(1, T):  # the only loop over frames, over small tables
        m1 = acc[:, :, None] + pa[None]  # (z', a', a)
        back_a[t] = m1.argmin(1)
        m1 = m1.min(1)  # (z', a)
        m2 = m1[:, None, :] + pz[:, :, None]  # (z', z, a)
        back_z[t] = m2.argmin(0)
        acc = m2.min(0) + cost[t]
    zi, ai = np.zeros(T, dtype=np.int64), np.zeros(T, dtype=np.int64)
    zi[-1], ai[-1] = np.unravel_index(int(acc.argmin()), acc.shape)
    for t in range(T - 1, 0, -1):
        zp = back_z[t, zi[t], ai[t]]
        zi[t - 1], ai[t - 1] = zp, back_a[t, zp, ai[t]]
    return zi, ai
