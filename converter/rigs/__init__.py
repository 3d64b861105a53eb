"""Rig profiles: map canonical roles (VRM 1.0 humanoid names) to one rig's bone names."""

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

__all__ = [
    "NO_PROFILE",
    "RigProfile",
    "RigProfileError",
    "apply_profile",
    "builtin_profile",
    "builtin_profiles",
    "detect_profile",
    "load_profile",
]
