"""What a BVH file says about its rig: names, hierarchy, offsets, channels, end sites, axes and units.

Kept with a clip so that writing it back reproduces the same rig (names, axes, units, channel orders,
end sites). Offsets and end sites stay in the file's own units and axes; `axis_matrix` and `unit`
convert them to our glTF world (Y up, signer faces +Z, signer's left +X, metres).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..skeleton import Skeleton

AXIS_VECTORS = {
    "+X": (1.0, 0.0, 0.0),
    "-X": (-1.0, 0.0, 0.0),
    "+Y": (0.0, 1.0, 0.0),
    "-Y": (0.0, -1.0, 0.0),
    "+Z": (0.0, 0.0, 1.0),
    "-Z": (0.0, 0.0, -1.0),
}
UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001, "in": 0.0254}
POSITION_MODES = ("absolute", "additive")


def axis_matrix(up: str, left: str) -> np.ndarray:
    """C (3x3): file coordinates -> glTF (v_gltf = C @ v_file). The signer faces left x up."""
    if up not in AXIS_VECTORS or left not in AXIS_VECTORS:
        raise ValueError(f"axes must be one of {sorted(AXIS_VECTORS)}, got up={up!r} left={left!r}")
    u, lft = np.array(AXIS_VECTORS[up]), np.array(AXIS_VECTORS[left])
    if abs(float(u @ lft)) > 0.5:
        raise ValueError(f"up ({up}) and left ({left}) must be different axes")
    return np.stack([lft, u, np.cross(lft, u)])


def rotation_order(channels: tuple[str, ...]) -> str:
    """'ZXY' from ('Xposition', ..., 'Zrotation', 'Xrotation', 'Yrotation')."""
    return "".join(c[0].upper() for c in channels if c.lower().endswith("rotation"))


def rotation_groups(channels, starts) -> dict[str, tuple[list[int], list[list[int]]]]:
    """Joints grouped by rotation channel order: order -> (joint indices, their rotation columns).

    Converting one group at a time keeps Euler conversion batched over frames and joints."""
    groups: dict[str, tuple[list[int], list[list[int]]]] = {}
    for j, chans in enumerate(channels):
        order = rotation_order(chans)
        if order:
            joints, cols = groups.setdefault(order, ([], []))
            joints.append(j)
            cols.append([int(starts[j]) + k for k, c in enumerate(chans) if c.lower().endswith("rotation")])
    return groups


def depth_first_order(parents) -> list[int]:
    """Joint indices in the order a BVH HIERARCHY lists them (children in index order)."""
    children: dict[int, list[int]] = {}
    for j, p in enumerate(parents):
        children.setdefault(int(p), []).append(j)
    order, stack = [], list(reversed(children.get(-1, [])))
    while stack:
        j = stack.pop()
        order.append(j)
        stack.extend(reversed(children.get(j, [])))
    return order


@dataclass(frozen=True, eq=False)
class BvhFormat:
    names: tuple[str, ...]
    parents: tuple[int, ...]
    offsets: np.ndarray  # (J, 3) OFFSET as in the file (file units and axes)
    channels: tuple[tuple[str, ...], ...]  # per joint, as written (e.g. Xposition ... Zrotation ...)
    end_sites: tuple[tuple[int, tuple[float, float, float]], ...] = ()  # (joint, OFFSET in file units)
    up: str = "+Y"
    left: str = "+X"
    unit: float = 0.01  # metres per file unit
    # How position channels combine with OFFSET: Blender writes absolute values (the channel replaces
    # OFFSET); three.js's BVHLoader and many tools add the channel to OFFSET.
    position_mode: str = "absolute"
    frame_time: float | None = None
    profile: str = "none"
    roles: tuple[tuple[str, str], ...] = ()  # role -> joint name, as detected when read

    def __post_init__(self) -> None:
        n = len(self.names)
        object.__setattr__(self, "offsets", np.asarray(self.offsets, dtype=np.float64).reshape(n, 3))
        if len(self.parents) != n or len(self.channels) != n:
            raise ValueError("names, parents and channels must have one entry per joint")
        if self.position_mode not in POSITION_MODES:
            raise ValueError(f"position_mode must be one of {POSITION_MODES}")
        axis_matrix(self.up, self.left)  # validates the axes
        if depth_first_order(self.parents) != list(range(n)):
            raise ValueError("BVH joints must be listed depth first (as the HIERARCHY nests them)")

    @property
    def axis_matrix(self) -> np.ndarray:
        return axis_matrix(self.up, self.left)

    @property
    def joint_count(self) -> int:
        return len(self.names)

    def skeleton(self, name: str | None = None) -> Skeleton:
        """The rig in our world: metres, glTF axes, world-aligned identity rests."""
        off = self.offsets @ self.axis_matrix.T * self.unit
        return Skeleton(
            names=tuple(self.names),
            parents=np.array(self.parents),
            offsets=off,
            rest_rotations=np.tile([0.0, 0.0, 0.0, 1.0], (self.joint_count, 1)),
            roles=dict(self.roles),
            name=name or self.profile,
        )

    def with_(self, **changes) -> BvhFormat:
        return replace(self, **changes)

    @classmethod
    def for_skeleton(
        cls, skeleton: Skeleton, up: str = "+Y", left: str = "+X", unit: float = 0.01, order: str = "ZXY"
    ) -> BvhFormat:
        """A plain BVH layout for one of our skeletons: root with 6 channels at OFFSET 0 (so absolute and
        additive readers agree), every other joint 3 rotation channels, an end site on each leaf along
        its bone (same length: our skeletons store no tails)."""
        if sorted(order.upper()) != ["X", "Y", "Z"]:
            raise ValueError(f"rotation order must be a permutation of XYZ, got {order!r}")
        C = axis_matrix(up, left)
        dfs = depth_first_order(skeleton.parents)
        new_index = {old: new for new, old in enumerate(dfs)}
        parents = tuple(-1 if skeleton.parents[j] < 0 else new_index[int(skeleton.parents[j])] for j in dfs)
        off = skeleton.offsets[dfs] @ C / unit  # C is orthogonal: file = C^T @ gltf
        off[0] = 0.0
        rot = tuple(f"{a}rotation" for a in order.upper())
        chans = [("Xposition", "Yposition", "Zposition", *rot)] + [rot] * (skeleton.joint_count - 1)
        leaves = [j for j in range(1, len(dfs)) if j not in parents]
        ends = tuple((j, tuple(float(x) for x in off[j])) for j in leaves)
        return cls(
            names=tuple(skeleton.names[j] for j in dfs),
            parents=parents,
            offsets=off,
            channels=tuple(chans),
            end_sites=ends,
            up=up,
            left=left,
            unit=unit,
            position_mode="additive",
            profile=skeleton.name,
            roles=tuple(skeleton.roles.items()),
        )
