"""Compile a demo sign description (spec.Sign) into a clip (Motion) on a skeleton with roles.

Per channel (each hand's wrist path, hand orientation, handshape; head; face; activity) the keys are
joined by minimum-jerk profiles (zero velocity and acceleration at every key); a wrist passing `via`
points follows a smooth spline through them with the same profile over the whole segment. The arms
are solved by two-bone IK (converter.ik) from the shoulder to the wrist target, the hand is aimed to
its orientation in the torso frame, half of the forearm twist goes to the elbow joint (less wrist
candy-wrapping). A little spine, hip and head motion follows how active the hands are.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.spatial.transform import Rotation

from ...face import FACE_INDEX
from ...ik import solve_two_bone
from ...motion import Motion
from ...quat import slerp, twist_angle
from ...skeleton import Skeleton
from .hand import PARAM_COUNT, HandGeometry, finger_rotations, shape_params
from .handshapes import Handshape, handshape
from .spec import Hand, Key, Sign, direction

FPS = 60.0
SIDES = {"dom": "right", "ndom": "left"}
# Torso frame axes in world at rest (x back = -Z, y up = +Y, z left = +X), as matrix columns.
TORSO_BASIS = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])
# The rest pose (gest:PAUSENPOSITION): arms hanging relaxed beside the thighs, elbows a little bent,
# palms towards the body. Every clip starts and ends here.
REST = Hand(pos=(-10.0, -23.0, -22.0), fingers=(-0.3, -1.0, 0.05), palm="in", shape="rest")
REST_HANDS = {"dom": REST, "ndom": REST.mirrored()}
ELBOW_HINT = (0.45, -1.0, -0.4)  # torso-frame direction the right elbow bends towards (mirrored left)


def min_jerk(tau: np.ndarray) -> np.ndarray:
    """Minimum-jerk progress 10t^3 - 15t^4 + 6t^5 on [0, 1]."""
    t = np.clip(tau, 0.0, 1.0)
    return t * t * t * (10.0 + t * (-15.0 + 6.0 * t))


def _segments(key_t: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Segment index and min-jerk progress of every frame time."""
    i = np.clip(np.searchsorted(key_t, t, side="right") - 1, 0, len(key_t) - 2)
    span = key_t[i + 1] - key_t[i]
    return i, min_jerk((t - key_t[i]) / span)


def _lerp(values: np.ndarray, i: np.ndarray, s: np.ndarray) -> np.ndarray:
    v = np.asarray(values, dtype=float)
    w = s.reshape((-1,) + (1,) * (v.ndim - 1))
    return v[i] + w * (v[i + 1] - v[i])


def _spline(points: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Catmull-Rom curve through `points` (m, 3) at arc-length fractions `u` (N,)."""
    m = len(points)
    ext = np.vstack([2 * points[0] - points[1], points, 2 * points[-1] - points[-2]])

    def at(g: np.ndarray) -> np.ndarray:
        j = np.clip(np.floor(g).astype(int), 0, m - 2)
        w = (g - j)[:, None]
        p0, p1, p2, p3 = ext[j], ext[j + 1], ext[j + 2], ext[j + 3]
        return 0.5 * ((2 * p1) + (p2 - p0) * w + (2 * p0 - 5 * p1 + 4 * p2 - p3) * w**2
                      + (3 * p1 - p0 - 3 * p2 + p3) * w**3)

    dense_g = np.linspace(0.0, m - 1, 64 * (m - 1) + 1)
    dense = at(dense_g)
    length = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(dense, axis=0), axis=1))])
    return at(np.interp(u * length[-1], length, dense_g))


@dataclass(frozen=True)
class _Channel:
    times: np.ndarray
    values: list


def _channel(keys: list[Key], pick, rest) -> _Channel:
    """Values per key of one channel: the key's own, else the previous one; rest at both ends."""
    times, values, current = [], [], rest
    for k in keys:
        v = pick(k)
        current = current if v is None else v
        times.append(k.t)
        values.append(current)
    return _Channel(np.array(times), values)


def _expand(sign: Sign) -> list[Key]:
    """Rest key at 0 and at the end, holds written out, times checked."""
    keys = [Key(0.0, dom=REST_HANDS["dom"], ndom=REST_HANDS["ndom"], face={}, head=(0.0, 0.0, 0.0))]
    for k in sorted(sign.keys, key=lambda k: k.t):
        keys.append(k)
        if k.hold > 0:
            keys.append(Key(k.t + k.hold))
    keys.append(Key(sign.duration, dom=REST_HANDS["dom"], ndom=REST_HANDS["ndom"], face={},
                    head=(0.0, 0.0, 0.0)))
    t = np.array([k.t for k in keys])
    if np.any(np.diff(t) < 1.0 / FPS):
        raise ValueError(f"{sign.gloss}: key times must increase by at least one frame: {t.round(3)}")
    return keys


class Rig:
    """What compiling needs of a skeleton, computed once: roles, arm lengths, rest directions, hands."""

    def __init__(self, skeleton: Skeleton) -> None:
        self.skeleton = skeleton
        self.rest_q, self.rest_p = skeleton.rest_world()
        self.hands = {s: HandGeometry.from_skeleton(skeleton, s) for s in ("right", "left")}

    def idx(self, role: str) -> int:
        return self.skeleton.role_index(role)

    @cached_property
    def arms(self) -> dict[str, dict]:
        out = {}
        for side in ("right", "left"):
            s, e, w = (self.rest_p[self.idx(side + r)] for r in ("UpperArm", "LowerArm", "Hand"))
            axis = (w - s) / np.linalg.norm(w - s)
            bend = (e - s) - np.dot(e - s, axis) * axis
            out[side] = dict(
                upper=np.linalg.norm(e - s), lower=np.linalg.norm(w - e),
                upper_dir=(e - s) / np.linalg.norm(e - s), lower_dir=(w - e) / np.linalg.norm(w - e),
                bend_dir=bend / np.linalg.norm(bend), twist_axis=(w - e) / np.linalg.norm(w - e),
            )
        return out


def orientation_matrix(fingers: np.ndarray, palm: np.ndarray) -> np.ndarray:
    """Columns (fingers, palm, fingers x palm), the palm made perpendicular to the fingers: the hand's
    orientation in the torso frame, mapping hand-frame coordinates (f, n, f x n) onto it."""
    f = np.asarray(fingers, float) / np.linalg.norm(fingers)
    n = np.asarray(palm, float) - np.dot(palm, f) * f
    if np.linalg.norm(n) < 1e-6:
        raise ValueError(f"palm {tuple(np.round(palm, 3))} is parallel to fingers {tuple(np.round(f, 3))}")
    n /= np.linalg.norm(n)
    return np.stack([f, n, np.cross(f, n)], axis=-1)


def _hand_frames(hands: list[Hand], side: str) -> np.ndarray:
    """Torso-frame rotations (quaternions, one per key) taking (e1, e2) to (fingers, palm)."""
    m = [orientation_matrix(direction(h.fingers, side), direction(h.palm, side)) for h in hands]
    return Rotation.from_matrix(np.stack(m)).as_quat()


def _shape(h: Hand) -> Handshape:
    return handshape(h.shape) if isinstance(h.shape, str) else h.shape


def _spine_rotations(rig: Rig, rot: np.ndarray, activity: np.ndarray, head: np.ndarray) -> None:
    """Small body motion that follows the hands' activity, and the head keys (degrees)."""
    a = activity[:, None]
    lean = Rotation.from_rotvec(a * np.radians([1.2, -0.8, 0.0]))  # lean in, turn towards the right hand
    for role in ("spine", "chest", "upperChest"):
        rot[:, rig.idx(role)] = lean.as_quat()
    rot[:, rig.idx("hips")] = Rotation.from_rotvec(a * np.radians([-0.6, 0.5, 0.0])).as_quat()
    h = np.radians(head)
    # yaw about +Y turns the face to the signer's left; pitch about +X tips it down; tilt left = -Z.
    nod = np.radians(2.0) * activity  # the head follows the hands a little
    turn = Rotation.from_euler("YXZ", np.stack([h[:, 0], h[:, 1] + nod, -h[:, 2]], axis=1))
    part = Rotation.from_rotvec(turn.as_rotvec() * 0.4)
    rot[:, rig.idx("neck")] = part.as_quat()
    rot[:, rig.idx("head")] = (part.inv() * turn).as_quat()


def _clamp_wrist(hand_local: Rotation, lower_local: Rotation, axis: np.ndarray,
                 limits: tuple[float, float]) -> Rotation:
    """The nearest hand rotation within (wrist bend, forearm twist) degrees: the twist of forearm and
    hand together about the forearm bone is limited first, then the swing of the hand off its line."""
    bend_max, twist_max = np.radians(limits)
    q = hand_local.as_quat()
    total = twist_angle(q, axis) + twist_angle(lower_local.as_quat(), axis)
    excess = total - np.clip(total, -twist_max, twist_max)
    hand_local = hand_local * Rotation.from_rotvec(-excess[:, None] * axis[None, :])
    tw = twist_angle(hand_local.as_quat(), axis)
    twist = Rotation.from_rotvec(tw[:, None] * axis[None, :])
    swing = (hand_local * twist.inv()).as_rotvec()
    size = np.linalg.norm(swing, axis=1, keepdims=True)
    swing *= np.minimum(1.0, bend_max / np.maximum(size, 1e-12))
    return Rotation.from_rotvec(swing) * twist


def _solve_arm(rig: Rig, side: str, rot: np.ndarray, wq: np.ndarray, wp: np.ndarray,
               target_torso: np.ndarray, orient: Rotation, limits: tuple[float, float] | None = None) -> None:
    """Write upper arm, forearm and hand local rotations reaching the torso-frame targets.

    `limits` (wrist bend, forearm twist in degrees): where the hand's orientation would need more, it
    takes the nearest one within them (the demo's hand-authored keys never need it)."""
    chest = Rotation.from_quat(wq[:, rig.idx("upperChest")])
    basis = Rotation.from_matrix(TORSO_BASIS)
    chest_p = wp[:, rig.idx("upperChest")]
    target = chest_p + chest.apply(basis.apply(target_torso / 100.0))
    arm = rig.arms[side]
    hint = np.array(ELBOW_HINT) * (1.0 if side == "right" else np.array([1.0, 1.0, -1.0]))
    pole = (chest * basis).apply(np.tile(hint, (len(target), 1)))
    sol = solve_two_bone(wp[:, rig.idx(side + "UpperArm")], target, arm["upper"], arm["lower"], pole,
                         pole_is_direction=True)
    upper, lower = sol.rotations(arm["upper_dir"], arm["lower_dir"], arm["bend_dir"])
    clav = Rotation.from_quat(wq[:, rig.idx(side + "Shoulder")])
    hand_world = chest * basis * orient * Rotation.from_matrix(rig.hands[side].frame).inv()
    lower_local = upper.inv() * lower
    hand_local = lower.inv() * hand_world
    # Split the forearm twist: half at the elbow joint (about the forearm bone: the wrist stays put).
    ax = arm["twist_axis"]
    if limits is not None:
        hand_local = _clamp_wrist(hand_local, lower_local, ax, limits)
    twist = twist_angle(hand_local.as_quat(), ax)
    half = Rotation.from_rotvec(0.5 * twist[:, None] * ax[None, :])
    rot[:, rig.idx(side + "UpperArm")] = (clav.inv() * upper).as_quat()
    rot[:, rig.idx(side + "LowerArm")] = (lower_local * half).as_quat()
    rot[:, rig.idx(side + "Hand")] = (half.inv() * hand_local).as_quat()


def compile_sign(sign: Sign, rig: Rig, fps: float = FPS, limits: tuple[float, float] | None = None) -> Motion:
    """The clip of one sign on `rig.skeleton`: frame k at time k / fps, rest at both ends.
    `limits`: keep wrist bend and forearm twist within these degrees (see `_solve_arm`)."""
    sk = rig.skeleton
    keys = _expand(sign)
    T = int(round(sign.duration * fps)) + 1
    t = np.arange(T) / fps
    rot = sk.rest_pose(T)

    act = _channel(keys, lambda k: None if k.dom is None and k.ndom is None else 1.0, 0.0)
    act_v = np.array(act.values, float)
    act_v[0] = act_v[-1] = 0.0
    i, s = _segments(act.times, t)
    activity = _lerp(act_v, i, s)
    head_ch = _channel(keys, lambda k: k.head, (0.0, 0.0, 0.0))
    i, s = _segments(head_ch.times, t)
    head = _lerp(np.array(head_ch.values, float), i, s)
    _spine_rotations(rig, rot, activity, head)
    wq, wp = sk.fk(rot)

    for role, side in SIDES.items():
        ch = _channel(keys, lambda k, r=role: getattr(k, r), REST_HANDS[role])
        hands: list[Hand] = ch.values
        i, s = _segments(ch.times, t)
        pos = _lerp(np.array([h.pos for h in hands], float), i, s)
        for seg in range(len(hands) - 1):
            nxt = hands[seg + 1]
            frames = i == seg
            if nxt.via and ch.values[seg + 1] is getattr(keys[seg + 1], role) and np.any(frames):
                pts = np.array([hands[seg].pos, *nxt.via, nxt.pos], float)
                pos[frames] = _spline(pts, s[frames])
        quats = _hand_frames(hands, side)
        _solve_arm(rig, side, rot, wq, wp, pos, Rotation.from_quat(slerp(quats[i], quats[i + 1], s)), limits)
        params = _lerp(np.array([shape_params(_shape(h)) for h in hands]), i, s)
        assert params.shape[1] == PARAM_COUNT
        for r, q in finger_rotations(rig.hands[side], params).items():
            rot[:, rig.idx(r)] = q

    face_ch = _channel(keys, lambda k: k.face, {})
    weights = np.zeros((len(face_ch.values), len(FACE_INDEX)))
    for k, f in enumerate(face_ch.values):
        for name, w in f.items():
            weights[k, FACE_INDEX[name]] = w
    i, s = _segments(face_ch.times, t)
    face = np.clip(_lerp(weights, i, s), 0.0, 1.0)

    hips = np.zeros((T, 3))
    hips[:, 2] = 0.004 * activity  # weight forward a little while signing
    hips[:, 1] = -0.002 * activity
    return Motion(skeleton=sk, fps=fps, rotations=rot, root_translation=sk.offsets[0] + hips, face=face)
