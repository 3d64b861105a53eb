"""The default avatar: built from CC0 MakeHuman/MPFB2 data (PyPI wheel `anny`), and its skeleton.

`avatar_path()` is the committed GLB (assets/avatar/avatar.glb, a build product of
`mms-player avatar build`), `web_avatar_path()` its web form (the same model quantised and
compressed, for pages); `load_avatar_skeleton()` is its skeleton (assets/avatar/skeleton.json):
joint names, parents and offsets equal the GLB's joint nodes, rest rotations are identity.
"""

from __future__ import annotations

from pathlib import Path

from ..skeleton import Skeleton

ASSETS = Path(__file__).resolve().parents[2] / "assets" / "avatar"


def avatar_path() -> Path:
    """The default avatar GLB."""
    return ASSETS / "avatar.glb"


def web_avatar_path(avatar: Path | None = None) -> Path:
    """The web form of an avatar GLB (`avatar.web.glb` beside it; converter/avatar/web.py): what pages
    download. Default: the default avatar's."""
    avatar = avatar or avatar_path()
    return avatar.with_name(avatar.stem + ".web.glb")


def skeleton_path() -> Path:
    return ASSETS / "skeleton.json"


def load_avatar_skeleton() -> Skeleton:
    """The default avatar's skeleton (53 joints, MPFB game_engine rig, world-aligned rests, feet on y=0)."""
    # Read each time (53 joints, well under a millisecond): callers get arrays of their own.
    return Skeleton.load(skeleton_path())
