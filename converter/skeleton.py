"""Skeletons: joints, hierarchy, rest transforms, canonical roles, and batched forward kinematics.

Conventions (docs/architecture.md): the world is glTF's, metres, +Y up, the signer faces +Z, the
signer's left is +X. Quaternions are scipy's scalar-last `[x, y, z, w]`. Joint `j`'s local transform
is `T(offset_j) * R(rotation_j)` in its parent's frame; joint 0 is the only root and its offset is
its rest position in the world.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from .quat import quat_mul, quat_rotate


@dataclass(frozen=True, eq=False)
class Skeleton:
    names: tuple[str, ...]
    parents: np.ndarray  # (J,) int, -1 for the root; every parent comes before its children
    offsets: np.ndarray  # (J, 3) rest translation in the parent's frame (metres)
    rest_rotations: np.ndarray  # (J, 4) rest local rotation, xyzw
    roles: Mapping[str, str] = field(default_factory=dict)  # role -> joint name
    name: str = "skeleton"

    def __post_init__(self) -> None:
        n = len(self.names)
        parents = np.asarray(self.parents, dtype=np.int64)
        object.__setattr__(self, "parents", parents)
        object.__setattr__(self, "offsets", np.asarray(self.offsets, dtype=np.float64).reshape(n, 3))
        object.__setattr__(
            self, "rest_rotations", np.asarray(self.rest_rotations, dtype=np.float64).reshape(n, 4)
        )
        if parents.shape != (n,) or parents[0] != -1 or np.any(parents[1:] < 0):
            raise ValueError("skeleton needs exactly one root, at index 0")
        if np.any(parents[1:] >= np.arange(1, n)):
            raise ValueError("every joint's parent must come before it")
        if len(set(self.names)) != n:
            raise ValueError("joint names must be unique")
        unknown = [j for j in self.roles.values() if j not in self.index_of]
        if unknown:
            raise ValueError(f"roles name unknown joints: {unknown}")

    # -- look-ups -----------------------------------------------------------------------------
    @property
    def joint_count(self) -> int:
        return len(self.names)

    @cached_property
    def index_of(self) -> dict[str, int]:
        return {n: i for i, n in enumerate(self.names)}

    @cached_property
    def role_of(self) -> dict[str, str]:
        """joint name -> role (inverse of `roles`)."""
        return {j: r for r, j in self.roles.items()}

    def index(self, name: str) -> int:
        return self.index_of[name]

    def role_index(self, role: str) -> int:
        """Joint index playing `role`; KeyError when the rig lacks it."""
        return self.index_of[self.roles[role]]

    def has_role(self, role: str) -> bool:
        return role in self.roles

    @cached_property
    def depth(self) -> np.ndarray:
        d = np.zeros(self.joint_count, dtype=np.int64)
        for j in range(1, self.joint_count):
            d[j] = d[self.parents[j]] + 1
        return d

    @cached_property
    def levels(self) -> tuple[np.ndarray, ...]:
        """Joint indices grouped by depth: FK runs one vectorised step per level, not per joint."""
        return tuple(np.flatnonzero(self.depth == k) for k in range(int(self.depth.max()) + 1))

    def children(self, j: int) -> np.ndarray:
        return np.flatnonzero(self.parents == j)

    def descendants(self, j: int) -> np.ndarray:
        """`j` and every joint below it."""
        mask = np.zeros(self.joint_count, dtype=bool)
        mask[j] = True
        for k in range(j + 1, self.joint_count):
            mask[k] = mask[self.parents[k]]
        return np.flatnonzero(mask)

    # -- kinematics ---------------------------------------------------------------------------
    def rest_pose(self, frames: int = 1) -> np.ndarray:
        """(frames, J, 4) local rotations of the rest pose."""
        return np.broadcast_to(self.rest_rotations, (frames, self.joint_count, 4)).copy()

    def fk(
        self, rotations: np.ndarray, root_translation: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """World rotations (T, J, 4) and positions (T, J, 3) from local rotations (T, J, 4).

        `root_translation` (T, 3) is the root joint's world position (default: its rest offset).
        Quaternions are normalised first (as `Rotation.from_quat` would); the products are plain array
        arithmetic (converter.quat), a few times faster than building Rotation objects per level.
        """
        rot = np.asarray(rotations, dtype=np.float64)
        norm = np.linalg.norm(rot, axis=-1, keepdims=True)
        if not np.all(norm > 0):
            raise ValueError("found zero norm quaternions")  # as Rotation.from_quat
        rot = rot / norm
        T, J = rot.shape[:2]
        world_q = np.empty((T, J, 4))
        world_p = np.empty((T, J, 3))
        world_q[:, 0] = rot[:, 0]
        world_p[:, 0] = self.offsets[0] if root_translation is None else root_translation
        for idx in self.levels[1:]:
            par = self.parents[idx]
            pq = world_q[:, par]
            world_q[:, idx] = quat_mul(pq, rot[:, idx])
            off = np.broadcast_to(self.offsets[idx], pq.shape[:-1] + (3,))
            world_p[:, idx] = world_p[:, par] + quat_rotate(pq, off)
        return world_q, world_p

    def rest_world(self) -> tuple[np.ndarray, np.ndarray]:
        """World rotations (J, 4) and positions (J, 3) of the rest pose."""
        q, p = self.fk(self.rest_pose(1))
        return q[0], p[0]

    def local_from_world(self, world_rotations: np.ndarray) -> np.ndarray:
        """Inverse of the rotation part of FK: local rotations (T, J, 4) from world ones."""
        wq = np.asarray(world_rotations, dtype=np.float64)
        T, J = wq.shape[:2]
        local = np.empty_like(wq)
        local[:, 0] = wq[:, 0]
        par = self.parents[1:]
        pw = Rotation.from_quat(wq[:, par].reshape(-1, 4))
        cw = Rotation.from_quat(wq[:, 1:].reshape(-1, 4))
        local[:, 1:] = (pw.inv() * cw).as_quat().reshape(T, J - 1, 4)
        return local

    # -- (de)serialisation --------------------------------------------------------------------
    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "joints": [
                {
                    "name": n,
                    "parent": None if p < 0 else self.names[p],
                    "offset": [round(float(x), 7) for x in o],
                    "rest_rotation_xyzw": [round(float(x), 9) for x in r],
                }
                for n, p, o, r in zip(
                    self.names, self.parents, self.offsets, self.rest_rotations, strict=True
                )
            ],
            "roles": dict(self.roles),
        }

    @classmethod
    def from_dict(cls, data: Mapping) -> Skeleton:
        joints = data["joints"]
        names = tuple(j["name"] for j in joints)
        index = {n: i for i, n in enumerate(names)}
        parents = [-1 if j["parent"] is None else index[j["parent"]] for j in joints]
        return cls(
            names=names,
            parents=np.array(parents),
            offsets=np.array([j["offset"] for j in joints], dtype=float),
            rest_rotations=np.array([j.get("rest_rotation_xyzw", [0, 0, 0, 1]) for j in joints], float),
            roles=dict(data.get("roles", {})),
            name=data.get("name", "skeleton"),
        )

    def save(self, path: str | Path) -> None:
        Path(path).write_text(json.dumps(self.to_dict(), indent=1) + "\n", encoding="utf-8")

    @classmethod
    def load(cls, path: str | Path) -> Skeleton:
        return cls.from_dict(json.loads(Path(path).read_text(encoding="utf-8")))
