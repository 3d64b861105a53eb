"""A row's pose sequence being edited: local rotations plus cached world transforms (batched FK)."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ..quat import quat_inv, quat_mul, quat_rotate
from ..skeleton import Skeleton


class Pose:
    """Frames (n) x joints of one row. Edits set local rotations; world rotations and positions are
    computed on demand, per joint from its ancestors, and remembered until the next edit."""

    def __init__(self, skeleton: Skeleton, rotations: np.ndarray, root: np.ndarray,
                 copy: bool = True) -> None:
        """`copy=False` reads the arrays as they are (for measuring only: the pose must not be edited)."""
        self.skeleton = skeleton
        self.rotations = np.array(rotations, dtype=float, copy=copy or None)
        self.root = np.array(root, dtype=float, copy=copy or None)
        self._q: dict[int, np.ndarray] = {}
        self._p: dict[int, np.ndarray] = {}

    @property
    def frames(self) -> int:
        return len(self.rotations)

    def world_quat(self, j: int) -> np.ndarray:
        q = self._q.get(j)
        if q is None:
            p = int(self.skeleton.parents[j])
            local = np.ascontiguousarray(self.rotations[:, j])  # one strided read, then contiguous maths
            q = local if p < 0 else quat_mul(self.world_quat(p), local)
            self._q[j] = q
        return q

    def world_rot(self, j: int) -> Rotation:
        return Rotation.from_quat(self.world_quat(j))

    def position(self, j: int) -> np.ndarray:
        pos = self._p.get(j)
        if pos is None:
            p = int(self.skeleton.parents[j])
            if p < 0:
                pos = self.root
            else:
                pq = self.world_quat(p)
                off = np.broadcast_to(self.skeleton.offsets[j], pq.shape[:-1] + (3,))
                pos = self.position(p) + quat_rotate(pq, off)
            self._p[j] = pos
        return pos

    def solve_many(self, joints) -> None:
        """World rotations and positions of many joints at once into the caches, level by level of
        the hierarchy (one batched product per level instead of one per joint: the same numbers)."""
        parents = self.skeleton.parents
        level: dict[int, int] = {}

        def depth(j: int) -> int:  # 0: the parent is known (or j is the root)
            if j in level:
                return level[j]
            p = int(parents[j])
            d = 0 if p < 0 or (p in self._q and p in self._p) else depth(p) + 1
            level[j] = d
            return d

        for j in joints:
            if not (j in self._q and j in self._p):
                depth(int(j))
        if not level:
            return
        by_level: dict[int, list[int]] = {}
        for j, d in level.items():
            by_level.setdefault(d, []).append(j)
        for d in sorted(by_level):
            js = [j for j in by_level[d] if parents[j] >= 0]
            for j in by_level[d]:
                if parents[j] < 0:  # the root: its own rotation and the root translation
                    self.world_quat(j)
                    self.position(j)
            if not js:
                continue
            ps = [int(parents[j]) for j in js]
            pq = np.stack([self._q[p] for p in ps], axis=-2)
            pp = np.stack([self._p[p] for p in ps], axis=-2)
            q = quat_mul(pq, self.rotations[:, js])
            pos = pp + quat_rotate(pq, np.broadcast_to(self.skeleton.offsets[js], pp.shape))
            for i, j in enumerate(js):
                self._q[j] = np.ascontiguousarray(q[:, i])
                self._p[j] = np.ascontiguousarray(pos[:, i])

    def parent_world(self, j: int) -> Rotation:
        p = self.skeleton.parents[j]
        if p < 0:
            return Rotation.identity(self.frames)
        return self.world_rot(p)

    def _edited(self, top: int) -> None:
        """Forget the world transforms below an edited joint (its ancestors stay valid)."""
        moved = self.skeleton.descendants(top)
        for j in moved:
            self._q.pop(int(j), None)
            if j != top:  # a joint's own rotation does not move its position
                self._p.pop(int(j), None)

    def set_local(self, j: int, local: Rotation) -> None:
        self.rotations[:, j] = local.as_quat()
        self._edited(j)

    def set_local_q(self, j: int, local: np.ndarray) -> None:
        """`set_local` with xyzw arrays (n, 4) or (4,)."""
        self.rotations[:, j] = local
        self._edited(j)

    def set_world_chain(self, chain: list[int], new_world: list[Rotation]) -> None:
        """Give each joint of a parent-to-child chain a new world rotation (descendants follow)."""
        parent = self.parent_world(chain[0])
        for j, w in zip(chain, new_world, strict=True):
            self.rotations[:, j] = (parent.inv() * w).as_quat()
            parent = w
        self._edited(chain[0])

    def set_world_chain_q(self, chain: list[int], new_world: list[np.ndarray]) -> None:
        """`set_world_chain` with xyzw arrays."""
        p = int(self.skeleton.parents[chain[0]])
        parent = self.world_quat(p) if p >= 0 else np.array([0.0, 0.0, 0.0, 1.0])
        for j, w in zip(chain, new_world, strict=True):
            self.rotations[:, j] = quat_mul(quat_inv(parent), w)
            parent = w
        self._edited(chain[0])

    def copy(self) -> Pose:
        p = Pose(self.skeleton, self.rotations, self.root)
        p._q, p._p = dict(self._q), dict(self._p)
        return p
