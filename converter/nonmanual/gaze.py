"""Eye gaze: the eyes look at a target, frame by frame, with the head helping (docs/realization.md).

Targets: `addressee`, a point ADDRESSEE_DISTANCE in front of the signer's eyes at eye height (the
front camera's place); `domhand`/`ndomhand`, the palm centre (midway between the wrist and the
middle finger's knuckle) of that hand, followed as it moves; `left`/`right`/`up`/`down` and
`gazex`/`gazey`, a direction given by two angles from the chest's front, so that it turns with
the body. The avatar's eyes turn up to 30 deg to the side and down and 20 deg up
(converter/nonmanual/eyes.py), while hands in the signing space lie 40-80 deg below the line of
sight. So the head takes the part of a gaze shift that the eyes would do near the end of their
range: of an angle a, with E = COMFORT x the eyes' range, the head turns a - E tanh(a / E)
(almost nothing for small shifts, all but E of a large one, smooth in a). The eyes then aim
exactly, each from its own centre (they converge on a near hand), in the turned head.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..quat import quat_exp, quat_inv, quat_mul, quat_rotate
from ..realize.pose import Pose
from ..realize.rig import SIDES, Rig
from . import eyes as model
from .spans import Envelope, Span

ADDRESSEE_DISTANCE = 2.0  # m
COMFORT = 0.75  # of the eyes' range, used before the head helps (leaves room for convergence)
DIRECTIONS = {"left": (0.35, 0.0), "right": (-0.35, 0.0), "up": (0.0, 0.3), "down": (0.0, -0.35)}  # rad
MAX_HEAD = {"left": 1.2, "right": 1.2, "up": 0.6, "down": 1.0}  # rad: the head's share stays within


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-12)


class Eyes:
    """Where the eyes are on a rig: eye joints when it has them, else the eye model's offsets."""

    def __init__(self, rig: Rig) -> None:
        self.rig = rig
        self.head = rig.joint("head")
        self.joints = {s: rig.joint(s + "Eye") for s in ("left", "right")}
        sk = rig.skeleton
        _, rest = sk.rest_world()
        self.scale = float(rest[self.head, 1]) / model.AVATAR_HEAD_HEIGHT if self.head is not None else 1.0
        centres = [self.rest_position(s, rest) for s in ("left", "right")]
        middle = 0.5 * (centres[0] + centres[1])
        self.addressee = middle + np.array([0.0, 0.0, ADDRESSEE_DISTANCE])

    @property
    def has_joints(self) -> bool:
        return all(j is not None for j in self.joints.values())

    def rest_position(self, side: str, rest: np.ndarray) -> np.ndarray:
        j = self.joints[side]
        if j is not None:
            return rest[j]
        return rest[self.head] + model.EYE_OFFSET[side] * self.scale

    def position(self, pose: Pose, side: str) -> np.ndarray:
        """(T, 3) world centre of one eyeball."""
        j = self.joints[side]
        if j is not None:
            return pose.position(j)
        w = pose.world_quat(self.head)
        return pose.position(self.head) + quat_rotate(w, np.broadcast_to(model.EYE_OFFSET[side] * self.scale,
                                                                      w.shape[:-1] + (3,)))


def palm(pose: Pose, rig: Rig, side: str) -> np.ndarray:
    hand = rig.arm(side)["Hand"]
    knuckle = rig.joint(SIDES[side] + "MiddleProximal")
    if hand is None:
        raise ValueError(f"gaze at {side}hand: this rig has no {SIDES[side]}Hand role")
    p = pose.position(hand)
    return p if knuckle is None else 0.5 * (p + pose.position(knuckle))


def _target(span: Span, pose: Pose, rig: Rig, eyes: Eyes, origin: np.ndarray, at: np.ndarray) -> np.ndarray:
    """(n, 3) world unit directions from `origin` (n, 3) to the span's target, at frames `at`."""
    what = span.value[0]
    if what == "addressee":
        return _unit(eyes.addressee - origin)
    if what in ("domhand", "ndomhand"):
        return _unit(palm(pose, rig, what[:-4])[at] - origin)
    yaw, pitch = (span.value[1], span.value[2]) if what == "angles" else DIRECTIONS[what]
    chest = rig.joint("upperChest")
    local = np.broadcast_to(model.direction(np.float64(yaw), np.float64(pitch)), origin.shape)
    return local if chest is None else quat_rotate(pose.world_quat(chest)[at], local)


def _total(envelopes: Sequence[Envelope], frames: int) -> np.ndarray:
    total = np.zeros(frames)
    for e in envelopes:
        total[e.at] += e.weight
    return total


def blended(spans: Sequence[Span], envelopes: Sequence[Envelope], pose: Pose, rig: Rig, eyes: Eyes,
            origin: np.ndarray, head_q: np.ndarray, base: np.ndarray) -> np.ndarray:
    """Gaze directions (T, 3) in the head's frame `head_q` (T, 4): the spans' targets weighted by
    their envelopes, the recorded gaze `base` (T, 3, head frame) for what is left."""
    total = _total(envelopes, len(base))
    norm = np.maximum(total, 1.0)
    inv = quat_inv(head_q)
    d = base * np.maximum(1.0 - total, 0.0)[:, None]
    for span, e in zip(spans, envelopes, strict=True):
        seen = quat_rotate(inv[e.at], _target(span, pose, rig, eyes, origin[e.at], e.at))
        d[e.at] += (e.weight / norm[e.at])[:, None] * seen
    return _unit(d)


def _share(a: np.ndarray, eye: tuple[float, float], head: tuple[float, float]) -> np.ndarray:
    """The head's part of a gaze angle `a` (eye and head ranges: positive side, negative side)."""
    e = np.where(a >= 0, COMFORT * eye[0], COMFORT * eye[1])
    return np.clip(a - e * np.tanh(a / e), -head[1], head[0])


def head_share(spans: Sequence[Span], envelopes: Sequence[Envelope], pose: Pose, rig: Rig, eyes: Eyes,
               face: np.ndarray) -> np.ndarray:
    """(T, 4): the turn of the head (its rest-aligned frame) that brings the gaze targets within the
    eyes' comfortable range, seen from between the eyes."""
    head_q = pose.world_quat(eyes.head)
    origin = 0.5 * (eyes.position(pose, "left") + eyes.position(pose, "right"))
    base = _unit(model.pupil("left", face) + model.pupil("right", face))
    yaw, pitch = model.angles(blended(spans, envelopes, pose, rig, eyes, origin, head_q, base))
    yaw0, pitch0 = model.angles(base)
    # the narrower eye sets the range: looking left, the right eye turns inwards
    r_left, r_right = model.angle_range("left"), model.angle_range("right")
    lr = min(r_left["left"], r_right["left"]), min(r_left["right"], r_right["right"])
    ud = r_left["up"], r_left["down"]
    head_lr, head_ud = (MAX_HEAD["left"], MAX_HEAD["right"]), (MAX_HEAD["up"], MAX_HEAD["down"])
    # relative to the recorded gaze: where no span is on, the head is left exactly as it was
    h_yaw = _share(yaw, lr, head_lr) - _share(yaw0, lr, head_lr)
    h_pitch = _share(pitch, ud, head_ud) - _share(pitch0, ud, head_ud)
    turn_yaw = quat_exp(h_yaw[:, None] * np.array([0.0, 1.0, 0.0]))
    turn_pitch = quat_exp(-h_pitch[:, None] * np.array([1.0, 0.0, 0.0]))  # up = about -X
    return quat_mul(turn_yaw, turn_pitch)


def aim_eyes(spans: Sequence[Span], envelopes: Sequence[Envelope], pose: Pose, rig: Rig, eyes: Eyes,
             face: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Each eye aimed at the targets from its own centre in the (final) head: eyeLook* weights
    written into `face` (T, 52), or the eye joints turned on a rig that has them. Returns the
    eye angles (yaw, pitch) by side."""
    head_q = pose.world_quat(eyes.head)
    on = _total(envelopes, len(face)) > 0
    out: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for side in ("left", "right"):
        base = model.pupil(side, face)
        d = blended(spans, envelopes, pose, rig, eyes, eyes.position(pose, side), head_q, base)
        out[side] = model.angles(d)
    if eyes.has_joints:  # eye joints turn within the same range as the avatar's eyes
        for side, (yaw, pitch) in out.items():
            rng = model.angle_range(side)
            yaw, pitch = np.clip(yaw, -rng["right"], rng["left"]), np.clip(pitch, -rng["down"], rng["up"])
            j = eyes.joints[side]
            turn = quat_mul(quat_exp(yaw[:, None] * np.array([0.0, 1.0, 0.0])),
                            quat_exp(-pitch[:, None] * np.array([1.0, 0.0, 0.0])))
            world = np.where(on[:, None], quat_mul(head_q, turn), pose.world_quat(j))
            pose.set_world_chain_q([j], [world])
        return out
    for side, (yaw, pitch) in out.items():
        for col, w in model.weights_from_angles(side, yaw, pitch).items():
            face[on, col] = w[on]
    return out
