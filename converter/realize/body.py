"""The body as simple solids, from a rig's joints: capsules for the hands (palm and finger segments),
the torso, the neck and the head, the back plane, and the torso's axes. Used by the guards that keep
the arms human (arm.py, contact.py) and by the measurements of how human they are (plausibility.py).

Sizes scale with the rig: finger and palm radii with the hand's length (wrist to middle fingertip),
torso, neck and head with the shoulder width (on the default avatar 0.34 m). Every solid sits a
little inside the avatar's skin, so that a recorded contact (a hand on the chest or the chin) touches
it without entering it. Positions and rotations come from anything with `position(j)` (T, 3) and
`world_quat(j)` (T, 4), e.g. a `Pose`; on world-aligned rigs a joint's rest frame is the world's, so
local offsets below are in the rest pose's axes (+y up, +z forward, +x the signer's left).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Protocol

import numpy as np

from ..collision import Capsules
from ..quat import quat_inv, quat_rotate
from .pose import Pose
from .rig import SIDES, Rig

FINGERS = ("Thumb", "Index", "Middle", "Ring", "Little")
SEGMENTS = {"Thumb": ("Metacarpal", "Proximal", "Distal"), **{f: ("Proximal", "Intermediate", "Distal")
                                                               for f in FINGERS[1:]}}
TIP = 0.85  # the fingertip lies this fraction of the middle phalanx beyond the last joint
FINGER_RADIUS = 0.048  # x hand length (0.85 cm on the avatar's 18 cm hand)
PALM_RADIUS = 0.075  # x hand length
AVATAR_SHOULDERS = 0.34  # m: the default avatar's shoulder width, the scale of the sizes below
HEAD = ((0.0, 0.02, 0.012), (0.0, 0.075, 0.012), 0.080)  # head capsule in the head's frame (m, scaled)
NECK_RADIUS = 0.045  # m, scaled
BACK_DEPTH = 0.25  # x shoulder width: the back's skin behind the shoulder joints (avatar: 8.5 cm)


class Posed(Protocol):
    def position(self, j: int) -> np.ndarray: ...
    def world_quat(self, j: int) -> np.ndarray: ...


@dataclass(frozen=True, eq=False)
class Body:
    rig: Rig

    # -- sizes -----------------------------------------------------------------------------------
    @cached_property
    def _rest(self) -> tuple[np.ndarray, np.ndarray]:
        return self.rig.skeleton.rest_world()

    @cached_property
    def scale(self) -> float:
        """Shoulder width / the avatar's (1 on the default avatar)."""
        _, pos = self._rest
        r, left = self.rig.joint("rightUpperArm"), self.rig.joint("leftUpperArm")
        if r is None or left is None:
            return 1.0
        return float(np.linalg.norm(pos[r] - pos[left])) / AVATAR_SHOULDERS

    @cached_property
    def torso_radius(self) -> float:
        return self.rig.body_radius

    def hand_length(self, side: str) -> float:
        """Wrist to the tip of the middle finger at rest (0.18 m when the rig has no fingers)."""
        chain = self._finger_chain(side, "Middle")
        hand = self.rig.arm(side)["Hand"]
        if chain is None or hand is None:
            return 0.18 * self.scale
        _, pos = self._rest
        pts = [pos[hand]] + [pos[j] for j in chain]
        bones = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        return float(bones.sum() + TIP * bones[-1])

    # -- hands -----------------------------------------------------------------------------------
    def _finger_chain(self, side: str, finger: str) -> list[int] | None:
        s = SIDES[side]
        joints = [self.rig.joint(f"{s}{finger}{seg}") for seg in SEGMENTS[finger]]
        return None if any(j is None for j in joints) else joints

    @cached_property
    def _hand_layout(self) -> dict[str, tuple[list[tuple[int, int, np.ndarray | None]], np.ndarray,
                                               np.ndarray]]:
        """Per side: each capsule as (joint at a, joint at b, None) or, for a fingertip, (joint at a,
        -1, offset of the tip in that joint's frame), the radii and the groups (palm, fingers)."""
        sk = self.rig.skeleton
        out = {}
        for side in SIDES:
            hand = self.rig.arm(side)["Hand"]
            if hand is None:
                continue
            length = self.hand_length(side)
            pairs: list[tuple[int, int, np.ndarray | None]] = []
            radii: list[float] = []
            groups: list[int] = []  # 0: the palm, then one per finger (each group contiguous)
            chains = {f: self._finger_chain(side, f) for f in FINGERS}
            for finger, chain in chains.items():
                if chain is not None and finger != "Thumb":  # the palm: wrist to each knuckle
                    pairs.append((hand, chain[0], None))
                    radii.append(PALM_RADIUS * length)
                    groups.append(0)
            for g, (finger, chain) in enumerate(chains.items(), start=1):
                if chain is None:
                    continue
                r = FINGER_RADIUS * length * (1.1 if finger == "Thumb" else 1.0)
                for a, b in zip(chain[:-1], chain[1:], strict=True):
                    pairs.append((a, b, None))
                    radii.append(r)
                    groups.append(g)
                # the last phalanx: as long as TIP x the one before, along it (rests are world-aligned)
                pairs.append((chain[-1], -1, TIP * sk.offsets[chain[-1]]))
                radii.append(r)
                groups.append(g)
            if not pairs:  # no fingers: one capsule from the wrist along the hand
                kids = sk.children(hand)
                axis = sk.offsets[kids[0]] if len(kids) else sk.offsets[hand]
                axis = axis / max(float(np.linalg.norm(axis)), 1e-9)
                pairs, radii, groups = [(hand, -1, axis * 0.6 * length)], [PALM_RADIUS * length], [0]
            out[side] = (pairs, np.asarray(radii), np.asarray(groups))
        return out

    def hand(self, pose: Posed, side: str) -> Capsules | None:
        """The hand's capsules (T, n): palm (wrist to each knuckle) and three per finger."""
        layout = self._hand_layout.get(side)
        if layout is None:
            return None
        pairs, radii, groups = layout
        if hasattr(pose, "solve_many"):  # a Pose: all the hand's joints in a few batched steps
            pose.solve_many(sorted({j for j, _, _ in pairs} | {k for _, k, _ in pairs if k >= 0}))
        a, b = [], []
        for j, k, tip in pairs:
            pa = pose.position(j)
            a.append(pa)
            b.append(pose.position(k) if tip is None else
                     pa + quat_rotate(pose.world_quat(j), np.broadcast_to(tip, pa.shape)))
        return Capsules(np.stack(a, axis=-2), np.stack(b, axis=-2), radii, groups)

    @cached_property
    def _hand_ball(self) -> dict[str, tuple[np.ndarray, float]]:
        """Per side: the centre (in the hand's frame) and radius of a sphere holding the hand's
        capsules at rest, 10 % larger so that bent fingers stay inside it."""
        sk = self.rig.skeleton
        rest = Pose(sk, sk.rest_pose(1), sk.offsets[0][None])
        out = {}
        for side in SIDES:
            caps = self.hand(rest, side)
            if caps is None:
                continue
            hand = self.rig.arm(side)["Hand"]
            ends = np.concatenate([caps.a[0], caps.b[0]])
            centre = ends.mean(axis=0)
            radius = float((np.linalg.norm(ends - centre, axis=1) + np.tile(caps.radius, 2)).max())
            local = quat_rotate(quat_inv(rest.world_quat(hand)[0]), centre - rest.position(hand)[0])
            out[side] = (local, 1.1 * radius)
        return out

    def hand_sphere(self, pose: Posed, side: str) -> tuple[np.ndarray, float] | None:
        """A sphere (centre (T, 3), radius) around the hand, from the wrist alone (no finger joints):
        the cheap test before the capsules."""
        ball = self._hand_ball.get(side)
        if ball is None:
            return None
        hand = self.rig.arm(side)["Hand"]
        q = pose.world_quat(hand)
        return pose.position(hand) + quat_rotate(q, np.broadcast_to(ball[0], q.shape[:-1] + (3,))), ball[1]

    # -- the rest of the body --------------------------------------------------------------------
    def torso_axis(self, pose: Posed) -> tuple[np.ndarray, np.ndarray] | None:
        """The torso capsule's segment (T, 3) x 2, a radius inside both ends of the hips-neck line: the
        capsule then spans from the hip joint (not the thighs, beside which the hands rest) to the
        neck joint (the shoulder line, not the chin)."""
        hips, neck = self.rig.joint("hips"), self.rig.joint("neck")
        if hips is None or neck is None:
            return None
        lo, hi = pose.position(hips), pose.position(neck)
        along = hi - lo
        length = np.linalg.norm(along, axis=-1, keepdims=True)
        inset = np.minimum(self.torso_radius, 0.5 * length) / np.maximum(length, 1e-9)
        return lo + along * inset, hi - along * inset

    def solids(self, pose: Posed) -> Capsules | None:
        """Torso, neck and head capsules (T, k): what a hand must not enter."""
        sk = self.rig.skeleton
        parts_a, parts_b, radii = [], [], []
        torso = self.torso_axis(pose)
        if torso is not None:
            parts_a.append(torso[0])
            parts_b.append(torso[1])
            radii.append(self.torso_radius)
        neck, head = self.rig.joint("neck"), self.rig.joint("head")
        if neck is not None and head is not None and sk.parents[head] == neck:
            parts_a.append(pose.position(neck))
            parts_b.append(pose.position(head))
            radii.append(NECK_RADIUS * self.scale)
        if head is not None:
            q, p = pose.world_quat(head), pose.position(head)
            lo, hi, r = HEAD
            parts_a.append(p + quat_rotate(q, np.broadcast_to(np.multiply(lo, self.scale), p.shape)))
            parts_b.append(p + quat_rotate(q, np.broadcast_to(np.multiply(hi, self.scale), p.shape)))
            radii.append(r * self.scale)
        if not parts_a:
            return None
        return Capsules(np.stack(parts_a, axis=-2), np.stack(parts_b, axis=-2), np.asarray(radii))

    def axes(self, pose: Posed) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """The upper chest's (up, left, back) unit axes (T, 3) each, in the world."""
        top = self.rig.joint("upperChest")
        if top is None:
            return None
        q = pose.world_quat(top)
        shape = q.shape[:-1] + (3,)
        return tuple(quat_rotate(q, np.broadcast_to(v, shape)) for v in
                     ((0.0, 1.0, 0.0), (1.0, 0.0, 0.0), (0.0, 0.0, -1.0)))

    def back_plane(self, pose: Posed, axes: tuple | None = None) -> tuple[np.ndarray, np.ndarray] | None:
        """A point (T, 3) and the backward unit normal (T, 3) of the back plane: BACK_DEPTH x the
        shoulder width behind the shoulder joints (on the avatar, the skin of the upper back).
        `axes`: the pose's `axes`, if already at hand."""
        axes = self.axes(pose) if axes is None else axes
        r, left = self.rig.joint("rightUpperArm"), self.rig.joint("leftUpperArm")
        if axes is None or r is None or left is None:
            return None
        back = axes[2]
        mid = 0.5 * (pose.position(r) + pose.position(left))
        return mid + back * (BACK_DEPTH * AVATAR_SHOULDERS * self.scale), back

    def out(self, pose: Posed, side: str, axes: tuple | None = None) -> np.ndarray | None:
        """The direction away from the body's midline on an arm's side (T, 3)."""
        axes = self.axes(pose) if axes is None else axes
        if axes is None:
            return None
        return axes[1] if SIDES[side] == "left" else -axes[1]

