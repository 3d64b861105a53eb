"""The joints realisation edits, looked up once per skeleton by role (VRM names, converter/roles.py)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..roles import arm_roles, finger_roles, mirror_role
from ..skeleton import Skeleton

SIDES = {"dom": "right", "ndom": "left"}  # dominant = the signer's right (mirror swaps them later)


@dataclass(frozen=True, eq=False)
class Rig:
    skeleton: Skeleton

    def joint(self, role: str) -> int | None:
        sk = self.skeleton
        return sk.role_index(role) if sk.has_role(role) else None

    @cached_property
    def spine_chain(self) -> list[int]:
        """Joints from `spine` up to `upperChest` (the bones a torso inflection bends)."""
        top = self.joint("upperChest")
        hips = self.joint("hips")
        if top is None or hips is None:
            return []
        chain = [top]
        while self.skeleton.parents[chain[-1]] not in (hips, -1):
            chain.append(int(self.skeleton.parents[chain[-1]]))
        return chain[::-1] if self.skeleton.parents[chain[-1]] == hips else []

    @cached_property
    def neck_chain(self) -> list[int]:
        neck, head = self.joint("neck"), self.joint("head")
        if head is None:
            return []
        if neck is not None and self.skeleton.parents[head] == neck:
            return [neck, head]
        return [head]

    def arm(self, side: str) -> dict[str, int | None]:
        s = SIDES[side]
        return {k: self.joint(s + k) for k in ("Shoulder", "UpperArm", "LowerArm", "Hand")}

    def arm_ready(self, side: str) -> bool:
        a = self.arm(side)
        return all(a[k] is not None for k in ("UpperArm", "LowerArm", "Hand")) and self._ik_chain(a)

    def _ik_chain(self, a: dict[str, int | None]) -> bool:
        p = self.skeleton.parents
        return p[a["LowerArm"]] == a["UpperArm"] and p[a["Hand"]] == a["LowerArm"]

    def arm_joints(self, side: str) -> np.ndarray:
        """Every joint a `domarm`/`ndomarm` override replaces: clavicle to fingertips (with the
        fingertips' role-less descendants)."""
        sk = self.skeleton
        found = [sk.role_index(r) for r in arm_roles(SIDES[side]) if sk.has_role(r)]
        top = self.joint(SIDES[side] + "Shoulder") or self.joint(SIDES[side] + "UpperArm")
        if top is not None:
            found.extend(sk.descendants(top).tolist())
        return np.unique(np.asarray(found, dtype=np.int64))

    def finger_joints(self, side: str) -> np.ndarray:
        sk = self.skeleton
        return np.asarray([sk.role_index(r) for r in finger_roles(SIDES[side]) if sk.has_role(r)], int)

    @cached_property
    def mirror_map(self) -> np.ndarray:
        """Joint index -> its mirror partner (by role; by _l/_r/Left/Right naming otherwise)."""
        sk = self.skeleton
        out = np.arange(sk.joint_count)
        for j, name in enumerate(sk.names):
            role = sk.role_of.get(name)
            if role is not None and sk.has_role(mirror_role(role)):
                out[j] = sk.role_index(mirror_role(role))
                continue
            other = _mirror_name(name)
            if other in sk.index_of:
                out[j] = sk.index_of[other]
        return out

    @cached_property
    def body(self):
        """The body's solids and planes on this rig (converter.realize.body.Body), built once."""
        from .body import Body

        return Body(self)

    @cached_property
    def body_radius(self) -> float:
        """Radius of the torso capsule of the body guard, from the shoulder width."""
        _, pos = self.skeleton.rest_world()
        r, left = self.joint("rightUpperArm"), self.joint("leftUpperArm")
        if r is None or left is None:
            return 0.1
        return 0.3 * float(np.linalg.norm(pos[r] - pos[left]))


def _mirror_name(name: str) -> str:
    for a, b in (("_l", "_r"), ("_L", "_R"), ("Left", "Right"), ("left", "right"), ("_L_", "_R_")):
        if a in name:
            return name.replace(a, b)
        if b in name:
            return name.replace(b, a)
    return name
