"""`build_avatar()`: the default avatar GLB, reproducibly, from the anny wheel and the committed skeleton."""

from __future__ import annotations

import zipfile

from ..skeleton import Skeleton
from . import skeleton_path
from .glb import write_avatar_glb
from .model import build_model
from .source import open_anny


def build_avatar(wheel: zipfile.ZipFile | None = None, skeleton: Skeleton | None = None) -> bytes:
    """GLB bytes; the same inputs always give the same bytes."""
    skel = skeleton if skeleton is not None else Skeleton.load(skeleton_path())
    if wheel is None:
        with open_anny() as z:
            return write_avatar_glb(build_model(z, skel))
    return write_avatar_glb(build_model(wheel, skel))
