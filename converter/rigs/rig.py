"""Rig files: a rig's bones as a DCC tool keeps them, with each bone's own axes at rest.

Our skeletons are world-aligned (docs/architecture.md): a joint's rest frame is parallel to the world,
so a local rotation is a turn about world axes. Blender (and upstream's JSON) instead speak of a pose
bone's rotation relative to its rest *in the bone's own axes*: for a bone whose armature-space rest
orientation is R (Blender's `Bone.matrix_local`) and whose world-aligned local rotation is B,

    basis = R^-1 * B * R                      (Blender's `pose_bone.rotation_quaternion`)

A rig file (JSON) says what that needs::

    {"format": "mms-player-rig", "version": 1, "name": "...", "profile": "upstream-avasag",
     "axes": {"up": "+Z", "left": "+X"}, "unit": 1.0,
     "bones": [{"name", "parent", "head": [x, y, z], "tail": [x, y, z], "rest_quat_wxyz"}, ...]}

in the rig's own axes and units (`unit` metres per file unit), bones in the rig's order (parents
first). `profile` names the built-in rig profile whose roles the bones play (detected when absent).
Built-in rig files sit beside the profiles: `converter/rigs/profiles/<name>.rig.json`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from ..motion import Motion
from ..quat import quat_inv, quat_mul
from ..skeleton import Skeleton
from .profile import RigProfileError, builtin_profile, detect_profile, package_files, read_json_file

RIG_FORMAT = "mms-player-rig"
RIG_SUFFIX = ".rig.json"


def _axis_matrix(up: str, left: str) -> np.ndarray:
    from ..bvh.format import axis_matrix  # lazy: converter.bvh imports this package

    return axis_matrix(up, left)


@dataclass(frozen=True, eq=False)
class Rig:
    name: str
    names: tuple[str, ...]
    parents: tuple[int, ...]  # -1 for the root; parents come first
    heads: np.ndarray  # (B, 3) metres, in the rig's axes
    tails: np.ndarray  # (B, 3) metres, in the rig's axes
    rest: np.ndarray  # (B, 4) xyzw: bone axes -> rig axes at rest (Blender's Bone.matrix_local)
    up: str = "+Z"
    left: str = "+X"
    profile: str | None = None
    description: str = ""

    def __post_init__(self) -> None:
        n = len(self.names)
        if len(self.parents) != n or n == 0:
            raise ValueError("a rig needs one parent entry per bone, and at least one bone")
        if self.parents[0] != -1 or any(p < 0 or p >= j for j, p in enumerate(self.parents) if j):
            raise ValueError("a rig needs exactly one root bone, first, and every parent before its children")
        for key in ("heads", "tails"):
            object.__setattr__(self, key, np.asarray(getattr(self, key), float).reshape(n, 3))
        rest = np.asarray(self.rest, float).reshape(n, 4)
        object.__setattr__(self, "rest", rest / np.linalg.norm(rest, axis=1, keepdims=True))

    @property
    def axis_matrix(self) -> np.ndarray:
        return _axis_matrix(self.up, self.left)

    def bone_axes(self) -> np.ndarray:
        """(B, 4) xyzw: each bone's rest orientation in our world (C * R; the change of axes is a
        rotation, so basis = R^-1 B R holds the same in either world)."""
        return quat_mul(Rotation.from_matrix(self.axis_matrix).as_quat()[None], self.rest)

    def skeleton(self) -> Skeleton:
        """The rig as one of our skeletons: world-aligned rests, offsets from the heads, roles from the
        rig's profile (or detected from the names)."""
        heads = self.heads @ self.axis_matrix.T
        parents = np.array(self.parents)
        offsets = heads.copy()
        offsets[1:] -= heads[parents[1:]]
        prof = builtin_profile(self.profile) if self.profile else detect_profile(self.names)
        return Skeleton(names=self.names, parents=parents, offsets=offsets,
                        rest_rotations=np.tile([0.0, 0, 0, 1], (len(self.names), 1)),
                        roles=prof.resolve(self.names), name=self.name)

    def fits(self, skeleton: Skeleton) -> bool:
        """True when `skeleton` has every bone of this rig (so its motion needs no retargeting)."""
        return all(n in skeleton.index_of for n in self.names)

    # -- (de)serialisation ------------------------------------------------------------------------
    def to_dict(self) -> dict:
        bones = []
        for j, n in enumerate(self.names):
            w = self.rest[j]
            bones.append({"name": n, "parent": None if self.parents[j] < 0 else self.names[self.parents[j]],
                          "head": [round(float(x), 7) for x in self.heads[j]],
                          "tail": [round(float(x), 7) for x in self.tails[j]],
                          "rest_quat_wxyz": [round(float(x), 9) for x in (w[3], w[0], w[1], w[2])]})
        out: dict = {"format": RIG_FORMAT, "version": 1, "name": self.name, "description": self.description}
        if self.profile:
            out["profile"] = self.profile
        out.update({"axes": {"up": self.up, "left": self.left}, "unit": 1.0, "bones": bones})
        return out

    @classmethod
    def from_dict(cls, data: Mapping, where: str = "rig") -> Rig:
        if not isinstance(data, Mapping) or not isinstance(data.get("bones"), list) or not data["bones"]:
            raise RigProfileError(f"{where}: a rig file needs a non-empty list 'bones'")
        axes = data.get("axes") or {}
        up, left = axes.get("up", "+Z"), axes.get("left", "+X")
        try:
            _axis_matrix(up, left)
        except ValueError as e:
            raise RigProfileError(f"{where}: field 'axes': {e}") from None
        unit = data.get("unit", 1.0)
        if not isinstance(unit, (int, float)) or not unit > 0:
            raise RigProfileError(f"{where}: field 'unit' must be a positive number (metres per unit)")
        names, parents, heads, tails, rest = [], [], [], [], []
        index: dict[str, int] = {}
        for k, b in enumerate(data["bones"]):
            at = f"{where}: bones[{k}]"
            try:
                name = str(b["name"])
                parent = b.get("parent")
                head, tail = [float(x) for x in b["head"]], [float(x) for x in b.get("tail", b["head"])]
                w, x, y, z = (float(v) for v in b["rest_quat_wxyz"])
            except (KeyError, TypeError, ValueError):
                raise RigProfileError(
                    f"{at}: needs name, head [x, y, z] and rest_quat_wxyz [w, x, y, z]") from None
            if len(head) != 3 or len(tail) != 3:
                raise RigProfileError(f"{at}: head and tail must be [x, y, z]")
            if name in index:
                raise RigProfileError(f"{at}: bone name {name!r} is used twice")
            if parent is not None and parent not in index:
                raise RigProfileError(f"{at}: parent {parent!r} is not an earlier bone")
            if not abs(w * w + x * x + y * y + z * z - 1) < 1e-3:
                raise RigProfileError(f"{at}: rest_quat_wxyz is not a unit quaternion")
            index[name] = k
            names.append(name)
            parents.append(-1 if parent is None else index[parent])
            heads.append(head)
            tails.append(tail)
            rest.append([x, y, z, w])
        profile = data.get("profile")
        if profile is not None:
            try:
                builtin_profile(str(profile))
            except KeyError:
                raise RigProfileError(
                    f"{where}: field 'profile': no built-in rig profile {profile!r}") from None
        try:
            return cls(name=str(data.get("name") or where), names=tuple(names), parents=tuple(parents),
                       heads=np.array(heads) * unit, tails=np.array(tails) * unit,
                       rest=np.array(rest), up=up, left=left,
                       profile=None if profile is None else str(profile),
                       description=str(data.get("description", "")))
        except ValueError as e:
            raise RigProfileError(f"{where}: {e}") from None


def load_rig(path: str | Path) -> Rig:
    return Rig.from_dict(read_json_file(path, "rig file"), where=str(path))


@cache  # package data, read once; rigs are immutable
def builtin_rigs() -> tuple[Rig, ...]:
    return tuple(Rig.from_dict(data, where=name)
                 for name, data in package_files(lambda name: name.endswith(RIG_SUFFIX)))


def builtin_rig(name: str) -> Rig:
    for r in builtin_rigs():
        if r.name == name:
            return r
    raise KeyError(f"no built-in rig named {name!r}")


UPSTREAM_RIG = "upstream-avasag"


def upstream_rig() -> Rig:
    """The reference rig of upstream's MMS-Player (its JSON's bones, in its order)."""
    return builtin_rig(UPSTREAM_RIG)


def rig_for(skeleton: Skeleton, known: Rig | Mapping | None = None) -> Rig | None:
    """The rig whose bone axes apply to motion on `skeleton`: `known` (a dictionary's own rig, as a Rig
    or its JSON) when it fits, else a built-in rig with all its bones in the skeleton, else None."""
    if isinstance(known, Mapping):
        known = Rig.from_dict(known, where="the dictionary's rig.json")
    for rig in ([known] if known is not None else []) + list(builtin_rigs()):
        if rig.fits(skeleton):
            return rig
    return None


def pose_basis(motion: Motion, rig: Rig) -> np.ndarray:
    """(T, B, 4) xyzw, in the rig's bone order: each bone's rotation relative to its rest in its own axes
    (Blender's pose-bone rotation), `R^-1 * B * R` with B the world-aligned local rotation. `motion` must
    be on a skeleton that has every bone of the rig (`rig.fits`; retarget first otherwise).

    B is taken from world rotations relative to the skeleton's rest (`D = W * W_rest^-1`,
    `B = D_parent^-1 * D`), so skeletons whose rests are not world-aligned work as well."""
    sk = motion.skeleton
    idx = np.array([sk.index(n) for n in rig.names])
    world, _ = motion.world()
    rest_world, _ = sk.rest_world()
    D = quat_mul(world, quat_inv(rest_world)[None])  # (T, J, 4) turn from rest, about world axes
    parents = np.array(rig.parents)
    Dj = D[:, idx]
    Dp = np.where((parents < 0)[None, :, None], np.array([0.0, 0, 0, 1]), D[:, idx[np.maximum(parents, 0)]])
    B = quat_mul(quat_inv(Dp), Dj)
    R = rig.bone_axes()[None]
    out = quat_mul(quat_mul(quat_inv(R), B), R)
    return out / np.linalg.norm(out, axis=-1, keepdims=True)
