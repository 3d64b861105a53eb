"""Canonical joint roles: the VRM 1.0 humanoid bone names, and their sides."""

from __future__ import annotations

_SIDED = (
    "Shoulder", "UpperArm", "LowerArm", "Hand",
    "ThumbMetacarpal", "ThumbProximal", "ThumbDistal",
    "IndexProximal", "IndexIntermediate", "IndexDistal",
    "MiddleProximal", "MiddleIntermediate", "MiddleDistal",
    "RingProximal", "RingIntermediate", "RingDistal",
    "LittleProximal", "LittleIntermediate", "LittleDistal",
    "UpperLeg", "LowerLeg", "Foot", "Toes", "Eye",
)
CENTRE: tuple[str, ...] = ("hips", "spine", "chest", "upperChest", "neck", "head", "jaw")
RIGHT: tuple[str, ...] = tuple("right" + s for s in _SIDED)
LEFT: tuple[str, ...] = tuple("left" + s for s in _SIDED)
ROLES: tuple[str, ...] = CENTRE + RIGHT + LEFT

FINGER_SUFFIXES: tuple[str, ...] = _SIDED[4:19]


def arm_roles(side: str) -> tuple[str, ...]:
    """Roles of one arm, clavicle to fingertips (what a `domarm`/`ndomarm` override replaces)."""
    return tuple(side + s for s in _SIDED[:19])


def finger_roles(side: str) -> tuple[str, ...]:
    return tuple(side + s for s in FINGER_SUFFIXES)


def mirror_role(role: str) -> str:
    """The same role on the other side (`rightHand` <-> `leftHand`); centre roles map to themselves."""
    if role.startswith("right"):
        return "left" + role[5:]
    if role.startswith("left"):
        return "right" + role[4:]
    return role
