"""Rig profiles: which of a rig's bones plays which canonical (VRM 1.0 humanoid) role.

A profile is a small JSON document::

    {"name": "mixamo", "description": "...", "strip_prefix": "^mixamorig\\\\d*[:_]",
     "axes": {"up": "+Y", "left": "+X"}, "unit": 0.01, "roles": {"hips": "mixamorig:Hips", ...}}

`roles` is required; `strip_prefix` (a regular expression removed from bone names before matching, so
`mixamorig1:Hips` matches `mixamorig:Hips`), `axes` and `unit` (metres per file unit) are hints for
formats that do not say them. Bone names match case-insensitively.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field, replace
from functools import cache
from importlib import resources
from pathlib import Path

from ..roles import ROLES
from ..skeleton import Skeleton

_AXES = {"+X", "-X", "+Y", "-Y", "+Z", "-Z"}


class RigProfileError(ValueError):
    """A profile file that cannot be used (names the file and the field)."""


@dataclass(frozen=True)
class RigProfile:
    name: str
    roles: Mapping[str, str]  # VRM role -> bone name
    description: str = ""
    strip_prefix: str = ""
    up: str | None = None  # "+Y", "+Z", ...: the rig's up axis in its own files
    left: str | None = None  # the signer's left in the rig's own files
    unit: float | None = None  # metres per file unit
    extra: Mapping[str, object] = field(default_factory=dict)

    def key(self, bone: str) -> str:
        """The form a bone name is compared in (prefix stripped, lower case)."""
        if self.strip_prefix:
            bone = _compiled(self.strip_prefix).sub("", bone)
        return bone.lower()

    def resolve(self, names: Iterable[str]) -> dict[str, str]:
        """role -> the actual joint name among `names`, for every role this rig has."""
        by_key: dict[str, str] = {}
        for n in names:
            by_key.setdefault(self.key(n), n)
        out = {}
        for role, bone in self.roles.items():
            hit = by_key.get(self.key(bone))
            if hit is not None:
                out[role] = hit
        return out

    def score(self, names: Iterable[str]) -> float:
        """How well this profile covers a rig (0..1): matched bones over the smaller of the profile's
        bone count and the rig's joint count (so a partial rig, e.g. upper body only, still matches)."""
        names = list(names)
        found = len(self.resolve(names))
        return found / min(len(self.roles), len(names)) if found >= 3 else 0.0

    @classmethod
    def from_dict(cls, data: Mapping, where: str = "profile") -> RigProfile:
        if not isinstance(data, Mapping):
            raise RigProfileError(f"{where}: a rig profile must be a JSON object")
        roles = data.get("roles")
        if not isinstance(roles, Mapping) or not roles:
            raise RigProfileError(f"{where}: field 'roles' must be a non-empty object role -> bone name")
        unknown = sorted(r for r in roles if r not in ROLES)
        if unknown:
            raise RigProfileError(f"{where}: field 'roles' has unknown VRM roles {unknown}")
        bad = sorted(r for r, b in roles.items() if not isinstance(b, str) or not b)
        if bad:
            raise RigProfileError(f"{where}: field 'roles': bone names must be non-empty text ({bad})")
        axes = data.get("axes") or {}
        for k in ("up", "left"):
            if k in axes and axes[k] not in _AXES:
                raise RigProfileError(f"{where}: field 'axes.{k}' must be one of {sorted(_AXES)}")
        unit = data.get("unit")
        if unit is not None and not (isinstance(unit, (int, float)) and unit > 0):
            raise RigProfileError(f"{where}: field 'unit' must be a positive number (metres per unit)")
        prefix = data.get("strip_prefix", "") or ""
        try:
            re.compile(prefix)
        except re.error as e:
            raise RigProfileError(f"{where}: field 'strip_prefix' is not a regular expression: {e}") from None
        known = {"name", "description", "strip_prefix", "axes", "unit", "roles"}
        return cls(
            name=str(data.get("name") or where),
            roles=dict(roles),
            description=str(data.get("description", "")),
            strip_prefix=prefix,
            up=axes.get("up"),
            left=axes.get("left"),
            unit=None if unit is None else float(unit),
            extra={k: v for k, v in data.items() if k not in known},
        )

    def to_dict(self) -> dict:
        out: dict = {"name": self.name, "description": self.description}
        if self.strip_prefix:
            out["strip_prefix"] = self.strip_prefix
        if self.up or self.left:
            out["axes"] = {k: v for k, v in (("up", self.up), ("left", self.left)) if v}
        if self.unit is not None:
            out["unit"] = self.unit
        out["roles"] = dict(self.roles)
        return out


@cache
def _compiled(pattern: str) -> re.Pattern:
    return re.compile(pattern)


NO_PROFILE = RigProfile(name="none", roles={}, description="No known rig: no roles.")


def read_json_file(path: str | Path, what: str) -> object:
    """A JSON file's content; RigProfileError naming the file and `what` it should be otherwise."""
    p = Path(path)
    try:
        return json.loads(p.read_text(encoding="utf-8"))
    except OSError as e:
        raise RigProfileError(f"{p}: cannot read {what} ({e.strerror})") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise RigProfileError(f"{p}: not a JSON {what} ({e})") from None


def load_profile(path: str | Path) -> RigProfile:
    """A user-supplied profile file (JSON)."""
    return RigProfile.from_dict(read_json_file(path, "rig profile"), where=str(path))


@cache  # package data, read once; profiles are immutable
def builtin_profiles() -> tuple[RigProfile, ...]:
    """The profiles shipped in converter/rigs/profiles/*.json, sorted by name."""
    return tuple(RigProfile.from_dict(data, where=name) for name, data in package_files(_is_profile))


def _is_profile(name: str) -> bool:
    return name.endswith(".json") and not name.endswith(".rig.json")  # rig files: converter/rigs/rig.py


def package_files(keep: Callable[[str], bool]) -> list[tuple[str, object]]:
    """(file name, parsed JSON) of the files in converter/rigs/profiles/ whose name `keep` accepts."""
    folder = resources.files(__package__) / "profiles"
    return [(f.name, json.loads(f.read_text(encoding="utf-8")))
            for f in sorted(folder.iterdir(), key=lambda f: f.name) if keep(f.name)]


def builtin_profile(name: str) -> RigProfile:
    for p in builtin_profiles():
        if p.name == name:
            return p
    raise KeyError(f"no built-in rig profile named {name!r}")


def detect_profile(
    names: Iterable[str], candidates: Iterable[RigProfile] | None = None, min_score: float = 0.5
) -> RigProfile:
    """The profile whose bone names best cover `names`; `NO_PROFILE` when none covers `min_score`.

    Ties go to the profile matching more bones, then more with the same spelling. A rig needs at least
    3 matching bones.
    """
    names = list(names)
    best, best_key = NO_PROFILE, (min_score, 0, 0)
    for p in candidates if candidates is not None else builtin_profiles():
        found = p.resolve(names)
        exact = sum(1 for r, n in found.items() if p.roles[r] == n)  # ties: same spelling wins
        key = (p.score(names), len(found), exact)
        if key[0] >= min_score and key > best_key:
            best, best_key = p, key
    return best


def apply_profile(skeleton: Skeleton, profile: RigProfile) -> Skeleton:
    """The same skeleton with `roles` filled from `profile` (roles the rig lacks are left out)."""
    return replace(skeleton, roles=profile.resolve(skeleton.names))
