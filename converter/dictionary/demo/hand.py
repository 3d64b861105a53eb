"""Finger rotations from handshape parameters, batched over frames, for either hand of a skeleton.

Everything is computed in the hand's rest frame, which on a world-aligned rig is the world at rest:
a finger joint's local rotation is a rotation about rest-world axes. The hand frame comes from the
rest geometry: f = wrist to middle knuckle, r = towards the thumb side across the knuckles,
n = out of the palm.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from ...skeleton import Skeleton
from .handshapes import FINGERS, Handshape

PARAM_COUNT = 24  # 12 finger flexions, 4 spreads, thumb metacarpal (3) and proximal (3) directions, ip, roll


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _signed_angle(a: np.ndarray, b: np.ndarray, axis: np.ndarray) -> float:
    return float(np.arctan2(np.dot(np.cross(a, b), axis), np.dot(a, b)))


def shape_params(h: Handshape) -> np.ndarray:
    """A handshape as one parameter vector (degrees; the thumb direction as hand-frame components)."""
    flex = np.array(h.fingers, dtype=float).reshape(-1)
    t = h.thumb
    dirs = [_unit(np.array(t.direction, float)), _unit(np.array(t.proximal, float))]
    return np.concatenate([flex, h.spread, *dirs, [t.ip, t.roll]])


@dataclass(frozen=True)
class HandGeometry:
    """Rest frame and per-finger flexion axes of one hand."""

    side: str  # "right" | "left"
    f: np.ndarray
    r: np.ndarray
    n: np.ndarray
    finger_axes: np.ndarray  # (4, 3) flexion axis per long finger
    finger_rest_curl: np.ndarray  # (4, 3) radians already flexed at rest (MCP, PIP, DIP)
    spread_sign: np.ndarray  # (4,) sign turning a positive spread away from the middle finger
    thumb_dir: np.ndarray  # (3,) rest metacarpal direction
    thumb_proximal: np.ndarray  # (3,) rest proximal segment direction

    @property
    def frame(self) -> np.ndarray:
        """Columns f, n, f x n: the hand's rest frame as a matrix (used to aim the whole hand)."""
        return np.stack([self.f, self.n, np.cross(self.f, self.n)], axis=-1)

    @classmethod
    def from_skeleton(cls, sk: Skeleton, side: str) -> HandGeometry:
        _, p = sk.rest_world()

        def pos(role: str) -> np.ndarray:
            return p[sk.role_index(side + role)]

        wrist = pos("Hand")
        f = _unit(pos("MiddleProximal") - wrist)
        across = pos("IndexProximal") - pos("LittleProximal")
        r = _unit(across - np.dot(across, f) * f)
        # Right hand: n = r x f (palm forward, fingers up -> thumb towards the signer's left); mirrored left.
        n = np.cross(r, f) if side == "right" else np.cross(f, r)
        axes, curls, signs = [], [], []
        for k, finger in enumerate(FINGERS):
            knuckle, mid, tip = (pos(finger + s) for s in ("Proximal", "Intermediate", "Distal"))
            meta, b0, b1 = _unit(knuckle - wrist), _unit(mid - knuckle), _unit(tip - mid)
            axis = _unit(np.cross(meta, n))
            c1, c2 = _signed_angle(meta, b0, axis), _signed_angle(b0, b1, axis)
            axes.append(axis)
            curls.append([c1, c2, 0.7 * c2])  # the distal bone has no child: assume it follows the PIP
            towards_thumb = np.sign(np.dot(np.cross(n, b0), r))
            signs.append(towards_thumb if k <= 1 else -towards_thumb)
        t0 = _unit(pos("ThumbProximal") - pos("ThumbMetacarpal"))
        t1 = _unit(pos("ThumbDistal") - pos("ThumbProximal"))
        return cls(
            side=side, f=f, r=r, n=n,
            finger_axes=np.array(axes), finger_rest_curl=np.array(curls), spread_sign=np.array(signs),
            thumb_dir=t0, thumb_proximal=t1,
        )


def _about(axis: np.ndarray, angle: np.ndarray) -> Rotation:
    """Rotations about one fixed axis by (T,) angles in radians."""
    return Rotation.from_rotvec(np.asarray(angle)[:, None] * axis[None, :])


def finger_rotations(geo: HandGeometry, params: np.ndarray) -> dict[str, np.ndarray]:
    """Local rotations (T, 4) per finger role of one hand from handshape parameters (T, PARAM_COUNT)."""
    P = np.asarray(params, dtype=float)
    T = P.shape[0]
    flex = np.radians(P[:, :12].reshape(T, 4, 3))
    spread = np.radians(P[:, 12:16])
    out: dict[str, np.ndarray] = {}
    for k, finger in enumerate(FINGERS):
        axis, rest = geo.finger_axes[k], geo.finger_rest_curl[k]
        mcp = _about(geo.n, geo.spread_sign[k] * spread[:, k]) * _about(axis, flex[:, k, 0] - rest[0])
        out[geo.side + finger + "Proximal"] = mcp.as_quat()
        out[geo.side + finger + "Intermediate"] = _about(axis, flex[:, k, 1] - rest[1]).as_quat()
        out[geo.side + finger + "Distal"] = _about(axis, flex[:, k, 2] - rest[2]).as_quat()
    # Thumb: aim the metacarpal, roll it, aim the proximal segment (in the metacarpal's frame), and
    # bend the tip on in the plane of that last bend.
    def frame_vec(c: np.ndarray) -> np.ndarray:
        return _unit(c[:, :1] * geo.f + c[:, 1:2] * geo.r + c[:, 2:3] * geo.n)

    meta, prox = frame_vec(P[:, 16:19]), frame_vec(P[:, 19:22])
    roll_sign = 1.0 if geo.side == "right" else -1.0
    m = Rotation.from_rotvec(meta * (roll_sign * np.radians(P[:, 23]))[:, None]) * _swing(geo.thumb_dir, meta)
    prox_local = m.inv().apply(prox)
    p = _swing(geo.thumb_proximal, prox_local)
    bend = np.cross(np.broadcast_to(geo.thumb_dir, prox_local.shape), prox_local)
    size = np.linalg.norm(bend, axis=-1, keepdims=True)
    fallback = np.cross(geo.thumb_dir, geo.n)
    bend = np.where(size > 1e-3, bend / np.maximum(size, 1e-12), fallback / np.linalg.norm(fallback))
    ip = Rotation.from_rotvec(p.inv().apply(bend) * np.radians(P[:, 22])[:, None])
    out[geo.side + "ThumbMetacarpal"] = m.as_quat()
    out[geo.side + "ThumbProximal"] = p.as_quat()
    out[geo.side + "ThumbDistal"] = ip.as_quat()
    return out


def _swing(a: np.ndarray, b: np.ndarray) -> Rotation:
    """Minimal rotations taking unit a (3,) or (T, 3) onto unit b (T, 3)."""
    a = np.broadcast_to(a, b.shape)
    cross = np.cross(a, b)
    sin = np.linalg.norm(cross, axis=-1, keepdims=True)
    cos = np.sum(a * b, axis=-1)
    return Rotation.from_rotvec(cross / np.maximum(sin, 1e-12) * np.arctan2(sin[:, 0], cos)[:, None])
