"""A row's pose sequence being edited: local rotations plus cached world transforms (batched FK)."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ..skeleton import Skeleton


class Pose:
    """Frames (n) x joints of one row. Edits set local rotations; world is recomputed lazily."""

    def __init__(self, skeleton: Skeleton, rotations: np.ndarray, root: np.ndarray) -> None:
        self.skeleton = skeleton
        self.rotations = np.array(rotations, dtype=float)
        self.root = np.array(root, dtype=float)
        self._world: tuple[np.ndarray, np.ndarray] | None = None

    @property
    def frames(self) -> int:
        return len(self.rotations)

    def world(self) -> tuple[np.ndarray, np.ndarray]:
        if self._world is None:
            self._world = self.skeleton.fk(self.rotations, self.root)
        return self._world

    def world_rot(self, j: int) -> Rotation:
        return Rotation.from_quat(self.world()[0][:, j])

    def position(self, j: int) -> np.ndarray:
        return self.world()[1][:, j]

    def parent_world(self, j: int) -> Rotation:
        p = self.skeleton.parents[j]
        if p < 0:
            return Rotation.identity(self.frames)
        return self.world_rot(p)

    def set_local(self, j: int, local: Rotation) -> None:
        self.rotations[:, j] = local.as_quat()
        self._world = None

    def set_world_chain(self, chain: list[int], new_world: list[Rotation]) -> None:
        """Give each joint of a parent-to-child chain a new world rotation (descendants follow)."""
        parent = self.parent_world(chain[0])
        for j, w in zip(chain, new_world, strict=True):
            self.rotations[:, j] = (parent.inv() * w).as_quat()
            parent = w
        self._world = None

    def copy(self) -> Pose:
        p = Pose(self.skeleton, self.rotations, self.root)
        p._world = self._world
        return p
