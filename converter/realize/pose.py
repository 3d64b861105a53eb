"""A row's pose sequence being edited: local rotations plus cached world transforms (batched FK)."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ..skeleton import Skeleton
from .frames import quat_mul, quat_rotate


def fast_fk(skeleton: Skeleton, rotations: np.ndarray, root: np.ndarray,
            levels: tuple[np.ndarray, ...] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Skeleton.fk in plain numpy quaternion arithmetic (no Rotation objects): realisation runs FK
    on every inflected row, where the object overhead would dominate. `levels` restricts it to some
    joints (each level's parents included in the previous ones); the others are left NaN."""
    T, J = rotations.shape[:2]
    wq = np.full((T, J, 4), np.nan)
    wp = np.full((T, J, 3), np.nan)
    wq[:, 0] = rotations[:, 0]
    wp[:, 0] = root
    for idx in (skeleton.levels if levels is None else levels)[1:]:
        par = skeleton.parents[idx]
        pq = wq[:, par]
        wq[:, idx] = quat_mul(pq, rotations[:, idx])
        wp[:, idx] = wp[:, par] + quat_rotate(pq, np.broadcast_to(skeleton.offsets[idx], pq.shape[:2] + (3,)))
    return wq, wp


class Pose:
    """Frames (n) x joints of one row. Edits set local rotations; world is recomputed lazily."""

    def __init__(self, skeleton: Skeleton, rotations: np.ndarray, root: np.ndarray,
                 levels: tuple[np.ndarray, ...] | None = None) -> None:
        self.skeleton = skeleton
        self.levels = levels  # FK only over these joints (by depth); None = all
        self.rotations = np.array(rotations, dtype=float)
        self.root = np.array(root, dtype=float)
        self._world: tuple[np.ndarray, np.ndarray] | None = None

    @property
    def frames(self) -> int:
        return len(self.rotations)

    def world(self) -> tuple[np.ndarray, np.ndarray]:
        if self._world is None:
            self._world = fast_fk(self.skeleton, self.rotations, self.root, self.levels)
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
        p = Pose(self.skeleton, self.rotations, self.root, self.levels)
        p._world = self._world
        return p
