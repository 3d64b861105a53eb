"""The default avatar: built from CC0 MakeHuman/MPFB2 data (PyPI wheel `anny`), and its skeleton.

`avatar_path()` is the committed GLB (assets/avatar/avatar.glb, a build product of
`mms-player avatar build`); `load_avatar_skeleton()` is its skeleton (assets/avatar/skeleton.json):
joint names, parents and offsets equal the GLB's joint nodes, rest rotations are identity.
"""

from __future__ import annotations

from pathlib import Path

from ..skeleton import Skeleton

ASSETS = Path(__file__).resolve().parents[2] / "assets" / "avatar"


def avatar_path() -> Path:
    """The default avatar GLB."""
    return ASSETS / "avatar.glb"


def skeleton_path() -> Path:
    return ASSETS / "skeleton.json"


def load_avatar_skeleton() -> Skeleton:
    """The default avatar's skeleton (53 joints, MPFB game_engine rig, world-aligned rests, feet on y=0)."""
    # Read each time (53 joints, well under a millisecond): callers get arrays of their own.
    return Skeleton.load(skeleton_path())
