"""Rig profiles: map canonical roles (VRM 1.0 humanoid names) to one rig's bone names. Rig files: a
rig's bones with their own rest axes (for Blender's and upstream's pose-bone convention)."""

from .profile import (
    NO_PROFILE,
    RigProfile,
    RigProfileError,
    apply_profile,
    builtin_profile,
    builtin_profiles,
    detect_profile,
    load_profile,
)
from .rig import Rig, builtin_rig, builtin_rigs, load_rig, pose_basis, rig_for, upstream_rig

__all__ = [
    "NO_PROFILE",
    "Rig",
    "RigProfile",
    "RigProfileError",
    "apply_profile",
    "builtin_profile",
    "builtin_profiles",
    "builtin_rig",
    "builtin_rigs",
    "detect_profile",
    "load_profile",
    "load_rig",
    "pose_basis",
    "rig_for",
    "upstream_rig",
]
