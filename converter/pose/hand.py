"""The avatar's hand as a kinematic model of MediaPipe's 21 hand points, and its batched fit to landmarks.

Points follow MediaPipe's order (converter/pose/landmarks.py): wrist, thumb CMC/MCP/IP/tip, then
MCP/PIP/DIP/tip of the index, middle, ring and little finger. The avatar has a joint at every point
but the five tips; a tip sits on along its distal bone (0.9 of the middle phalanx, 0.85 of the
thumb's proximal phalanx: where the avatar's mesh ends).

Parameters per frame (all relative to the avatar's rest hand, degrees become radians inside):

    per long finger (4 each): MCP flexion, MCP spread, PIP flexion, DIP flexion
    thumb (6): CMC rotation (3 components along the hand frame f, r, n), MCP flexion and
               abduction, IP flexion

plus the hand's world orientation G (a rotation matrix, updated multiplicatively). Flexion is about
each finger's rest flexion axis and positive towards the palm; PIP and DIP only flex (no sideways
bend); every parameter has a human range (`LOWER`, `UPPER`, from a straight finger), kept by
projection after each step. The fit is a damped Gauss-Newton (Levenberg-Marquardt) on all frames at
once, with a numerical Jacobian: one batched FK per parameter per iteration, no per-frame loops.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..dictionary.demo.hand import HandGeometry
from ..skeleton import Skeleton
from .filter import viterbi

LONG_FINGERS = ("Index", "Middle", "Ring", "Little")
_JOINTS = ("Proximal", "Intermediate", "Distal")
THUMB_JOINTS = ("ThumbMetacarpal", "ThumbProximal", "ThumbDistal")
FINGER_PARAMS = 16
PARAMS = FINGER_PARAMS + 6
PALM_POINTS = [0, 1, 5, 9, 13, 17]
TIP_FRACTION = 0.9
THUMB_TIP_FRACTION = 0.85

# Human ranges in degrees, from a straight finger (long fingers) or from the rest thumb.
# MCP flexion -25..95 (hyperextension to a fist), spread -20..25, PIP 0..110, DIP -10..85:
# the usual goniometric ranges of adult hands. Thumb CMC per component (below), MCP flexion -15..75,
# abduction +-20, IP -25..85 (CMC components +-42: at most 73 degrees in all).
_FINGER_LO = (-25.0, -20.0, 0.0, -10.0)
_FINGER_HI = (95.0, 25.0, 110.0, 85.0)
_THUMB_LO = (-42.0, -42.0, -42.0, -15.0, -20.0, -25.0)
_THUMB_HI = (42.0, 42.0, 42.0, 75.0, 20.0, 85.0)


def rotation_matrices(rotvec: np.ndarray) -> np.ndarray:
    """Rodrigues, batched: rotation vectors (..., 3) -> matrices (..., 3, 3), written out by element
    (this is the solver's hot spot)."""
    x, y, z = rotvec[..., 0], rotvec[..., 1], rotvec[..., 2]
    theta2 = x * x + y * y + z * z
    theta = np.sqrt(theta2)
    small = theta < 1e-8
    safe = np.where(small, 1.0, theta)
    a = np.where(small, 1.0 - theta2 / 6.0, np.sin(theta) / safe)  # sin(t)/t
    b = np.where(small, 0.5 - theta2 / 24.0, (1.0 - np.cos(theta)) / (safe * safe))  # (1-cos t)/t^2
    out = np.empty(rotvec.shape[:-1] + (3, 3))
    bxy, bxz, byz = b * x * y, b * x * z, b * y * z
    out[..., 0, 0] = 1.0 - b * (y * y + z * z)
    out[..., 1, 1] = 1.0 - b * (x * x + z * z)
    out[..., 2, 2] = 1.0 - b * (x * x + y * y)
    out[..., 0, 1], out[..., 1, 0] = bxy - a * z, bxy + a * z
    out[..., 0, 2], out[..., 2, 0] = bxz + a * y, bxz - a * y
    out[..., 1, 2], out[..., 2, 1] = byz - a * x, byz + a * x
    return out


def _about(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Matrices (B, 3, 3) of rotations by angles (B,) about one fixed unit axis (3,) or axes (B, 3)."""
    return rotation_matrices(np.asarray(angle)[..., None] * axis)


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


@dataclass(frozen=True)
class HandModel:
    """One hand of a skeleton: rest offsets of the 21 points and the axes the parameters turn about."""

    side: str
    geo: HandGeometry
    offsets: np.ndarray  # (21, 3) rest offset of each point from its parent point (world axes)
    lower: np.ndarray  # (PARAMS,) radians, relative to rest
    upper: np.ndarray
    neutral: np.ndarray  # (PARAMS,) a relaxed hand, relative to rest
    thumb_axes: np.ndarray  # (3, 3) MCP flexion, MCP abduction, IP flexion axes (rest)
    roles: tuple[str, ...]  # roles of the 16 jointed points, in point order (tips excluded)

    def finger_starts(self) -> np.ndarray:
        """Finger parameters the full fit starts from (FINGER_STARTS, P): relaxed, and curled (a finger
        pointing at the camera looks alike flexed or straight: both are tried)."""
        curled = self.neutral.copy()
        rest = self.geo.finger_rest_curl  # (4, 3)
        for k in range(4):
            curled[4 * k + 0] = np.radians(65.0) - rest[k, 0]
            curled[4 * k + 2] = np.radians(75.0) - rest[k, 1]
            curled[4 * k + 3] = np.radians(45.0) - rest[k, 2]
        return np.stack([self.neutral, curled])[:FINGER_STARTS]

    @property
    def palm_offsets(self) -> np.ndarray:
        """(6, 3) rest offsets from the wrist of the palm points (wrist, thumb CMC, the four MCPs)."""
        return self.offsets[PALM_POINTS]

    @classmethod
    def from_skeleton(cls, sk: Skeleton, side: str) -> HandModel:
        geo = HandGeometry.from_skeleton(sk, side)
        _, p = sk.rest_world()

        def pos(role: str) -> np.ndarray:
            return p[sk.role_index(side + role)]

        wrist = pos("Hand")
        pts = [wrist]
        chains = [THUMB_JOINTS] + [tuple(f + j for j in _JOINTS) for f in LONG_FINGERS]
        roles = ["Hand"]
        for k, chain in enumerate(chains):
            a, b, c = (pos(r) for r in chain)
            frac = THUMB_TIP_FRACTION if k == 0 else TIP_FRACTION
            pts += [a, b, c, c + frac * (c - b)]
            roles += list(chain)
        pts = np.array(pts)
        parents = parent_points()
        offsets = pts - np.where(parents[:, None] >= 0, pts[np.maximum(parents, 0)], 0.0)
        offsets[0] = 0.0
        # Finger limits are from a straight finger; the rig's rest is already a little flexed.
        rest_curl = np.degrees(geo.finger_rest_curl)  # (4, 3)
        flo, fhi = np.array(_FINGER_LO), np.array(_FINGER_HI)
        lower, upper, neutral = [], [], []
        for k in range(4):
            shift = np.array([rest_curl[k, 0], 0.0, rest_curl[k, 1], rest_curl[k, 2]])
            lower += list(flo - shift)
            upper += list(fhi - shift)
            neutral += list(np.array([15.0, 0.0, 20.0, 12.0]) - shift)
        lower += list(_THUMB_LO)
        upper += list(_THUMB_HI)
        neutral += [0.0] * 6
        t1 = _unit(pos("ThumbDistal") - pos("ThumbProximal"))
        a1 = _unit(np.cross(t1, geo.n))  # (the same formula mirrors itself for the left hand)
        a2 = _unit(np.cross(t1, a1))
        return cls(
            side=side, geo=geo, offsets=offsets,
            lower=np.radians(lower), upper=np.radians(upper), neutral=np.radians(neutral),
            thumb_axes=np.array([a1, a2, a1]), roles=tuple(side + r for r in roles),
        )

    # -- kinematics ----------------------------------------------------------------------------
    def _rotvecs(self, params: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Per finger joint (B, 15, 3) a first rotation (flexion, or the thumb's CMC turn) and a
        second one applied after it (spread or abduction), as rotation vectors about rest axes."""
        P = np.asarray(params, float)
        B = P.shape[0]
        g = self.geo
        first = np.zeros((B, 15, 3))
        second = np.zeros((B, 15, 3))
        cmc = P[:, 16:19]
        first[:, 0] = cmc[:, :1] * g.f + cmc[:, 1:2] * g.r + cmc[:, 2:3] * g.n
        first[:, 1] = P[:, 19:20] * self.thumb_axes[0]
        second[:, 1] = P[:, 20:21] * self.thumb_axes[1]
        first[:, 2] = P[:, 21:22] * self.thumb_axes[2]
        q = P[:, :16].reshape(B, 4, 4)  # finger: MCP flexion, spread, PIP, DIP
        axes = g.finger_axes  # (4, 3)
        first[:, 3::3] = q[:, :, 0, None] * axes
        second[:, 3::3] = (g.spread_sign * q[:, :, 1])[..., None] * g.n
        first[:, 4::3] = q[:, :, 2, None] * axes
        first[:, 5::3] = q[:, :, 3, None] * axes
        return first, second

    def joint_rotations(self, params: np.ndarray) -> np.ndarray:
        """Local rotation matrices (B, 15, 3, 3) of the 15 finger joints (point order, tips excluded)."""
        first, second = self._rotvecs(params)
        return rotation_matrices(second) @ rotation_matrices(first)

    def points(self, params: np.ndarray, orientation: np.ndarray) -> np.ndarray:
        """World offsets from the wrist (B, 21, 3) of the 21 points for params (B, P) and the hand's
        world orientation (B, 3, 3) relative to its rest."""
        return self.forward(params, orientation)[0]

    def forward(self, params: np.ndarray, orientation: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Points (B, 21, 3) and, per parameter, the world axis (B, PARAMS, 3) its rotation turns
        about at this pose (for the analytic Jacobian: d point = axis x (point - pivot)). The five
        chains go in step: 4 steps in all."""
        first, second = self._rotvecs(params)
        F, S = rotation_matrices(first), rotation_matrices(second)
        B = F.shape[0]
        F, S = F.reshape(B, 5, 3, 3, 3), S.reshape(B, 5, 3, 3, 3)
        off = self.offsets[1:].reshape(5, 4, 3)
        out = np.zeros((B, 21, 3))
        W = np.broadcast_to(orientation[:, None], (B, 5, 3, 3))
        before = []
        prev = np.zeros((B, 5, 3))
        for j in range(4):  # joint, joint, joint, tip: each point hangs off the previous frame
            prev = prev + np.einsum("bcij,cj->bci", W, off[:, j])
            out[:, 1 + j::4] = prev
            if j < 3:
                before.append(W)
                W = W @ S[:, :, j] @ F[:, :, j]
        g = self.geo
        axes = np.empty((B, PARAMS, 3))
        # long fingers: chains 1..4
        WS = before[0][:, 1:] @ S[:, 1:, 0]  # the MCP frame after spread, before flexion
        axes[:, 0:16:4] = np.einsum("bkij,kj->bki", WS, g.finger_axes)
        axes[:, 1:16:4] = np.einsum("bkij,j->bki", before[0][:, 1:], g.n) * g.spread_sign[:, None]
        axes[:, 2:16:4] = np.einsum("bkij,kj->bki", before[1][:, 1:], g.finger_axes)
        axes[:, 3:16:4] = np.einsum("bkij,kj->bki", before[2][:, 1:], g.finger_axes)
        # thumb: CMC rotation vector (left Jacobian of SO(3)), MCP flexion + abduction, IP
        v = first[:, 0]
        Jl = _left_jacobian(v)
        basis = np.stack([g.f, g.r, g.n], axis=-1)  # columns
        axes[:, 16:19] = np.einsum("bij,bjk,kl->bli", orientation, Jl, basis)
        WS = before[1][:, 0] @ S[:, 0, 1]
        axes[:, 19] = np.einsum("bij,j->bi", WS, self.thumb_axes[0])
        axes[:, 20] = np.einsum("bij,j->bi", before[1][:, 0], self.thumb_axes[1])
        axes[:, 21] = np.einsum("bij,j->bi", before[2][:, 0], self.thumb_axes[2])
        return out, axes


def _left_jacobian(v: np.ndarray) -> np.ndarray:
    """SO(3) left Jacobian (B, 3, 3) of rotation vectors (B, 3): exp(v + e) = exp(J e) exp(v)."""
    theta2 = np.sum(v * v, axis=-1)
    theta = np.sqrt(theta2)
    small = theta < 1e-6
    safe = np.where(small, 1.0, theta)
    a = np.where(small, 0.5 - theta2 / 24.0, (1 - np.cos(theta)) / (safe * safe))
    b = np.where(small, 1.0 / 6.0 - theta2 / 120.0, (theta - np.sin(theta)) / (safe ** 3))
    K = np.zeros(v.shape[:-1] + (3, 3))
    K[..., 0, 1], K[..., 0, 2] = -v[..., 2], v[..., 1]
    K[..., 1, 0], K[..., 1, 2] = v[..., 2], -v[..., 0]
    K[..., 2, 0], K[..., 2, 1] = -v[..., 1], v[..., 0]
    return np.eye(3) + a[..., None, None] * K + b[..., None, None] * (K @ K)


def _param_layout() -> tuple[np.ndarray, np.ndarray]:
    """Per parameter: the point it turns about (pivot) and the points it moves (PARAMS, 21)."""
    pivot = np.zeros(PARAMS, dtype=int)
    moves = np.zeros((PARAMS, 21), dtype=bool)
    for k in range(4):
        base = 1 + 4 * (k + 1)
        for i, j in enumerate((0, 0, 1, 2)):  # MCP flexion, spread, PIP, DIP
            pivot[4 * k + i] = base + j
            moves[4 * k + i, base + j + 1:base + 4] = True
    for i, j in zip(range(16, 22), (0, 0, 0, 1, 1, 2), strict=True):
        pivot[i] = 1 + j
        moves[i, 2 + j:5] = True
    return pivot, moves


PIVOT, MOVES = _param_layout()
# The (at most three) points each parameter moves, padded with its pivot (which it does not move).
MOVED = np.array([list(np.flatnonzero(row)) + [PIVOT[k]] * (3 - row.sum()) for k, row in enumerate(MOVES)])
MOVED_MASK = np.take_along_axis(MOVES, MOVED, axis=1).astype(float)
_ROWS = np.arange(PARAMS)[:, None]


def parent_points() -> np.ndarray:
    """Parent point of each of MediaPipe's 21 hand points (-1 for the wrist)."""
    par = [-1]
    for chain in range(5):
        base = 1 + 4 * chain
        par += [0, base, base + 1, base + 2]
    return np.array(par)


# -- fitting -------------------------------------------------------------------------------------
@dataclass(frozen=True)
class HandFit:
    params: np.ndarray  # (T, PARAMS)
    orientation: np.ndarray  # (T, 3, 3) world orientation of the hand relative to its rest
    scale: np.ndarray  # (T,) pixels per metre of the fit
    cost: np.ndarray  # (T,) mean squared 2D error in hand sizes


# Weights of the residuals: priors are in radians (divided by their softness), points in hand sizes.
PRIOR_SOFTNESS = np.radians(60.0)  # pull towards a relaxed hand: only decides what the points cannot
PRIOR_WEIGHT = 0.03
DIP_COUPLING = 0.1  # DIP follows 2/3 of the PIP (the tendons couple them) unless the points disagree
DIP_RATIO = 2.0 / 3.0
SCALE_SOFTNESS = 0.15  # per-frame hand scale may differ by ~8 % from the clip's (foreshortening)
SCALE_WEIGHT = 0.05
DEPTH_WEIGHT = 0.35  # MediaPipe's own hand z is noisy: it informs, the 2D points decide


def _similarity_residual(proj: np.ndarray, target: np.ndarray, weights: np.ndarray, size: np.ndarray,
                         scale: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """Residuals (B, 21, 2) of projected model points (metres) against target pixels after the best
    2D translation (and the best scale, when `scale` is None). Returns (residuals, scale used)."""
    w = weights[..., None]
    sw = w.sum(axis=1, keepdims=True)
    pm = (w * proj).sum(axis=1, keepdims=True) / sw
    tm = (w * target).sum(axis=1, keepdims=True) / sw
    pc, tc = proj - pm, target - tm
    if scale is None:
        s = (w * pc * tc).sum(axis=(1, 2)) / np.maximum((w * pc * pc).sum(axis=(1, 2)), 1e-12)
        s = np.maximum(s, 1e-6)
    else:
        s = scale
    res = w * (s[:, None, None] * pc - tc) / size[:, None, None]
    return res, s


def hand_size(points: np.ndarray) -> np.ndarray:
    """Wrist to middle-finger knuckle, per frame (the unit of every hand error)."""
    return np.linalg.norm(points[..., 9, :] - points[..., 0, :], axis=-1) + 1e-9


def project(points: np.ndarray) -> np.ndarray:
    """Front view of world points (..., 3) in image axes (x right = signer's left, y down)."""
    return points[..., :2] * _FLIP_Y


_FLIP_Y = np.array([1.0, -1.0])


class _Problem:
    """Residuals and their analytic Jacobian for a batch of frames.

    Unknowns per frame: a turn of the hand (3, left-multiplied onto G), the finger parameters (22,
    unless only the palm is fitted) and the log of the 2D scale relative to `base_scale`. The 2D
    translation is solved in closed form (weighted centroids). The priors are linear in the
    unknowns: their part of the normal equations is a constant matrix."""

    def __init__(self, model: HandModel, target: np.ndarray, weights: np.ndarray, depth: np.ndarray | None,
                 base_scale: np.ndarray, scale_prior: bool, fit_fingers: bool = True,
                 size: np.ndarray | None = None) -> None:
        self.model, self.target, self.weights, self.depth = model, target, weights, depth
        self.size = hand_size(target) if size is None else size
        self.base_scale, self.scale_prior, self.fit_fingers = base_scale, scale_prior, fit_fingers
        self.n = 3 + (PARAMS if fit_fingers else 0) + 1
        sw = weights.sum(1, keepdims=True)
        self.tc = target - (weights[..., None] * target).sum(1, keepdims=True) / sw[..., None]
        self.k2 = (weights / self.size[:, None])[..., None]  # (B, N, 1)
        self.wn = (weights / sw)[:, None, :, None]  # centroid weights (B, 1, N, 1)
        # the priors: r = Jp x_params + const, Jp constant
        rows = []
        if fit_fingers:
            rows.append(np.eye(PARAMS) * (PRIOR_WEIGHT / PRIOR_SOFTNESS))
            Jd = np.zeros((4, PARAMS))
            for k in range(4):
                Jd[k, 4 * k + 3] = DIP_COUPLING
                Jd[k, 4 * k + 2] = -DIP_COUPLING * DIP_RATIO
            rows.append(Jd)
        Jp = np.zeros((sum(len(r) for r in rows) + (1 if scale_prior else 0), self.n))
        at = 0
        for r in rows:
            Jp[at:at + len(r), 3:3 + PARAMS] = r
            at += len(r)
        if scale_prior:
            Jp[at, -1] = SCALE_WEIGHT / SCALE_SOFTNESS
        self.Jp = Jp
        self.Hp = Jp.T @ Jp

    def prior_residual(self, params: np.ndarray, log_s: np.ndarray) -> np.ndarray:
        m = self.model
        parts = []
        if self.fit_fingers:
            parts.append((params - m.neutral) * (PRIOR_WEIGHT / PRIOR_SOFTNESS))
            pip = params[:, [2, 6, 10, 14]] + m.geo.finger_rest_curl[:, 1]
            dip = params[:, [3, 7, 11, 15]] + m.geo.finger_rest_curl[:, 2]
            parts.append(DIP_COUPLING * (dip - DIP_RATIO * pip))
        if self.scale_prior:
            parts.append(log_s[:, None] * (SCALE_WEIGHT / SCALE_SOFTNESS))
        return np.concatenate(parts, axis=1) if parts else np.zeros((len(params), 0))

    def evaluate(self, params: np.ndarray, G: np.ndarray, log_s: np.ndarray,
                 jacobian: bool = True) -> tuple:
        """-> (cost (B,), gradient J^T r (B, n), Gauss-Newton matrix J^T J (B, n, n)) or the cost alone."""
        m, w = self.model, self.weights
        B = params.shape[0]
        if self.fit_fingers:
            pts, axes = m.forward(params, G)
        else:  # the palm points are rigid: wrist, thumb base and knuckles hang off the wrist only
            pts, axes = np.einsum("bij,nj->bni", G, m.palm_offsets), None
        s = self.base_scale * np.exp(log_s)
        proj = project(pts)
        pc = proj - (self.wn[:, 0] * proj).sum(1, keepdims=True)
        r_pts = (self.k2 * (s[:, None, None] * pc - self.tc)).reshape(B, -1)
        residuals = [r_pts]
        if self.depth is not None:  # target z (pixels, towards the camera = +z) relative to the mean
            zc = pts[..., 2] - pts[..., 2].mean(1, keepdims=True)
            dc = self.depth - self.depth.mean(1, keepdims=True)
            kz = DEPTH_WEIGHT * w / self.size[:, None]
            residuals.append(kz * (s[:, None] * zc - dc))
        r_prior = self.prior_residual(params, log_s)
        cost = sum((r * r).sum(1) for r in residuals) + (r_prior * r_prior).sum(1)
        if not jacobian:
            return cost, None, None
        # d points / d unknowns, x and y only unless there is depth: (B, n, N, 2 or 3)
        dims = 3 if self.depth is not None else 2
        dp = np.zeros((B, self.n, pts.shape[1], dims))
        # turn of the whole hand: e_k x p
        dp[:, 0, :, 1], dp[:, 1, :, 0] = -pts[..., 2], pts[..., 2]
        dp[:, 2, :, 0], dp[:, 2, :, 1] = -pts[..., 1], pts[..., 0]
        if dims == 3:
            dp[:, 0, :, 2], dp[:, 1, :, 2] = pts[..., 1], -pts[..., 0]
        if self.fit_fingers:  # each parameter moves at most three points: axis x (point - pivot)
            lever = pts[:, MOVED] - pts[:, PIVOT][:, :, None]  # (B, P, 3, 3)
            ax = axes[:, :, None, :]
            d = np.empty(lever.shape[:3] + (dims,))
            d[..., 0] = ax[..., 1] * lever[..., 2] - ax[..., 2] * lever[..., 1]
            d[..., 1] = ax[..., 2] * lever[..., 0] - ax[..., 0] * lever[..., 2]
            if dims == 3:
                d[..., 2] = ax[..., 0] * lever[..., 1] - ax[..., 1] * lever[..., 0]
            d *= MOVED_MASK[None, :, :, None]
            dp[:, 3 + _ROWS, MOVED] = d
        dxy = dp[..., :2] * _FLIP_Y
        dxy -= (self.wn * dxy).sum(2, keepdims=True)
        J = self.k2[:, None] * s[:, None, None, None] * dxy  # (B, n, N, 2)
        J[:, -1] = self.k2 * s[:, None, None] * pc  # d / d log s
        J = J.reshape(B, self.n, -1)
        grad = np.matmul(J, r_pts[..., None])[..., 0]
        H = np.matmul(J, np.swapaxes(J, 1, 2))
        if self.depth is not None:
            dz = dp[..., 2] - dp[..., 2].mean(2, keepdims=True)
            Jz = kz[:, None] * s[:, None, None] * dz
            Jz[:, -1] = kz * s[:, None] * zc
            grad += np.matmul(Jz, residuals[1][..., None])[..., 0]
            H += np.matmul(Jz, np.swapaxes(Jz, 1, 2))
        if r_prior.shape[1]:
            grad += r_prior @ self.Jp
            H += self.Hp
        return cost, grad, H


def _lm(problem: _Problem, params: np.ndarray, G: np.ndarray, iterations: int,
        log_s: np.ndarray | None = None) -> tuple:
    """Batched Levenberg-Marquardt; bounds kept by projection. Returns params, G, log_s, cost."""
    m = problem.model
    B, n = params.shape[0], problem.n
    log_s = np.zeros(B) if log_s is None else log_s
    mu = np.full(B, 1e-3)

    def step(dx: np.ndarray) -> tuple:
        P = params
        if problem.fit_fingers:
            P = np.clip(params + dx[:, 3:3 + PARAMS], m.lower, m.upper)
        return P, rotation_matrices(dx[:, :3]) @ G, np.clip(log_s + dx[:, -1], -1.5, 1.5)

    cost, grad, H = problem.evaluate(params, G, log_s)
    eye = np.eye(n)
    for _ in range(iterations):
        diag = np.einsum("bii->bi", H)
        A = H + mu[:, None, None] * (diag[:, :, None] * eye + 1e-9 * eye)
        dx = -np.linalg.solve(A, grad[..., None])[..., 0]
        P2, G2, s2 = step(dx)
        c2, g2, H2 = problem.evaluate(P2, G2, s2)
        better = c2 < cost
        params = np.where(better[:, None], P2, params)
        G = np.where(better[:, None, None], G2, G)
        log_s = np.where(better, s2, log_s)
        grad = np.where(better[:, None], g2, grad)
        H = np.where(better[:, None, None], H2, H)
        cost = np.where(better, c2, cost)
        mu = np.clip(np.where(better, mu * 0.3, mu * 8.0), 1e-9, 1e9)
    return params, G, log_s, cost


def _start_orientations() -> np.ndarray:
    """The 24 rotations of the cube group: every orientation is within 63 degrees of one."""
    from scipy.spatial.transform import Rotation

    return Rotation.create_group("O").as_matrix()


def _angle_between(Ga: np.ndarray, Gb: np.ndarray) -> np.ndarray:
    """Angles (radians) between rotation matrices (..., 3, 3)."""
    tr = np.einsum("...ij,...ij->...", Ga, Gb)
    return np.arccos(np.clip((tr - 1) / 2, -1.0, 1.0))


def fit_hand(model: HandModel, target: np.ndarray, weights: np.ndarray | None = None,
             depth: np.ndarray | None = None, segments: list[tuple[int, int]] | None = None,
             iterations: int = 12, forearm: np.ndarray | None = None,
             forearm_axis: np.ndarray | None = None) -> HandFit:
    """Fit the hand to landmarks: target (N, 21, 2) image pixels (x right, y down), weights (N, 21)
    (confidence; 0 = unknown point), depth (N, 21) towards the camera in pixels, or None when the
    file carries no depth. `segments`: (start, stop) frame ranges of separate clips fitted in one
    batch (default: one clip). Frames must have been gap-filled (every frame has points).
    `forearm` (N, 3, 3): the forearm's world rotation when known, `forearm_axis` (3,) its rest bone
    direction; hypotheses that bend or twist the wrist past its range are then priced out of the
    choice in step 3.

    1. The palm alone (wrist, thumb base, the four knuckles) from 24 start orientations, per frame;
       the HYPOTHESES best distinct palm orientations are kept (a flat palm's mirror-depth pair
       and the next best).
    2. Every hypothesis fitted in full (fingers free, scale free).
    3. One per frame chosen by dynamic programming within each clip: fit cost plus a price on
       turning the hand between frames, so the choice is temporally smooth.
    4. Each clip's hand scale fixed (upper quantile of its per-frame scales: the least
       foreshortened), then every frame refitted with that scale (softly).
    """
    N = target.shape[0]
    segments = segments or [(0, N)]
    w = np.ones((N, 21)) if weights is None else np.clip(weights, 0.0, 1.0)
    w = np.where(w > 0, 0.5 + 0.5 * w, 0.0) * POINT_WEIGHTS
    size = hand_size(target)
    starts = _start_orientations()
    S = len(starts)
    idx = np.arange(N)
    # 1. palm
    tgt = np.zeros((N * S, 21, 2))
    tgt[:, :6] = np.repeat(target[:, PALM_POINTS], S, axis=0)
    wp = np.zeros((N * S, 21))
    wp[:, :6] = np.repeat(w[:, PALM_POINTS], S, axis=0)
    G0 = np.tile(starts, (N, 1, 1))
    P0 = np.tile(model.neutral, (N * S, 1))
    tgt, wp = tgt[:, :6], wp[:, :6]  # the palm fit works on these six points alone
    s0 = _similarity_residual(project(np.einsum("bij,nj->bni", G0, model.palm_offsets)), tgt, wp,
                              np.repeat(size, S), None)[1]
    prob = _Problem(model, tgt, wp, None, s0, scale_prior=False, fit_fingers=False, size=np.repeat(size, S))
    _, Gp, _, cp = _lm(prob, P0, G0, 10)
    Gp, cp = Gp.reshape(N, S, 3, 3), cp.reshape(N, S)
    hyp = [cp.argmin(1)]
    taken = Gp[idx, hyp[0]][:, None]
    for _ in range(HYPOTHESES - 1):  # the next best palm orientation unlike those already taken
        near = (_angle_between(Gp[:, :, None], taken[:, None]) < np.radians(40)).any(2)
        hyp.append(np.where(near, np.inf, cp).argmin(1))
        taken = np.concatenate([taken, Gp[idx, hyp[-1]][:, None]], axis=1)
    K = HYPOTHESES
    # 2. full fit of every hypothesis, each from a relaxed and from a curled hand
    starts_p = model.finger_starts()
    F = len(starts_p)
    taken = np.repeat(taken, F, axis=1)
    K = K * F
    tgt, wk = np.repeat(target, K, axis=0), np.repeat(w, K, axis=0)
    Gk = taken.reshape(-1, 3, 3)
    Pk = np.tile(starts_p, (N * K // F, 1))
    s0 = _similarity_residual(project(model.points(Pk, Gk)), tgt, wk, np.repeat(size, K), None)[1]
    prob = _Problem(model, tgt, wk, None if depth is None else np.repeat(depth, K, axis=0), s0,
                    scale_prior=False)
    P, G, log_s, cost = _lm(prob, Pk, Gk, iterations)
    scale = (s0 * np.exp(log_s)).reshape(N, K)
    P, G, cost = P.reshape(N, K, -1), G.reshape(N, K, 3, 3), cost.reshape(N, K)
    if forearm is not None:
        bend, twist = wrist_angles(np.repeat(forearm, K, axis=0), G.reshape(-1, 3, 3), forearm_axis)
        over = (np.maximum(bend - WRIST_FREE, 0.0) ** 2 + np.maximum(np.abs(twist) - TWIST_FREE, 0.0) ** 2)
        cost = cost + WRIST_PRICE * over.reshape(N, K)
    # 3. dynamic programming over the hypotheses, per clip
    choice = np.concatenate([_smooth_choice(G[a:b], cost[a:b]) for a, b in segments])
    P, G, scale = P[idx, choice], G[idx, choice], scale[idx, choice]
    # 4. clip scale, refit
    clip_scale = np.empty(N)
    for a, b in segments:
        clip_scale[a:b] = np.quantile(scale[a:b], 0.8)
    prob = _Problem(model, target, w, depth, clip_scale, scale_prior=True)
    P, G, log_s, _ = _lm(prob, P, G, max(REFIT_ITERATIONS, iterations // 2), np.log(scale / clip_scale))
    scale = clip_scale * np.exp(log_s)
    res, _ = _similarity_residual(project(model.points(P, G)), target, w, size, scale)
    cost = (res ** 2).sum(axis=(1, 2)) / np.maximum(w.sum(1), 1)
    return HandFit(P, G, scale, cost)


# Fingertips count less: MediaPipe places them least surely, and there the avatar's proportions
# (shorter fingers for its palm than most hands) differ most.
TIP_WEIGHT = 0.5
POINT_WEIGHTS = np.where(np.isin(np.arange(21), [4, 8, 12, 16, 20]), TIP_WEIGHT, 1.0)
HYPOTHESES = 2  # palm orientations carried into the full fit
# Iterations of the last refit (one hypothesis per frame, so cheap): a hand whose bones cannot lay
# every joint on its landmarks (the avatar's short proximal phalanges) converges slowly there.
REFIT_ITERATIONS = 30
FINGER_STARTS = 2  # finger configurations each is fitted from
WRIST_FREE = np.radians(75.0)  # wrist bend (flexion/extension, deviation) that costs nothing
TWIST_FREE = np.radians(90.0)  # forearm twist from rest (pronation/supination) that costs nothing
WRIST_PRICE = 2.0  # cost units per radian^2 beyond them


def wrist_angles(forearm: np.ndarray, hand: np.ndarray, axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Bend (swing, radians) and twist (signed, about the forearm's rest `axis`) of the hand's world
    rotations (B, 3, 3) relative to the forearm's (B, 3, 3): a swing-twist split."""
    from scipy.spatial.transform import Rotation

    local = Rotation.from_matrix(np.swapaxes(forearm, 1, 2) @ hand).as_quat()
    twist = 2.0 * np.arctan2(local[:, :3] @ axis, local[:, 3])
    twist = (twist + np.pi) % (2 * np.pi) - np.pi
    swing = Rotation.from_quat(local) * Rotation.from_rotvec(-twist[:, None] * axis)
    return swing.magnitude(), twist
TURN_PRICE = 4.0  # cost units per radian^2 of hand turn between frames (the DP's smoothness price)


def _smooth_choice(G: np.ndarray, cost: np.ndarray) -> np.ndarray:
    """Per frame, which of K hypotheses (G (T, K, 3, 3), cost (T, K)) minimises the clip's total fit
    cost plus TURN_PRICE * turn^2 between consecutive frames."""
    turns = _angle_between(G[:-1, :, None], G[1:, None, :])  # (T-1, prev, cur)
    return viterbi(cost, TURN_PRICE * turns ** 2)
