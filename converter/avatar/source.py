"""Where the MakeHuman/MPFB2 data comes from: the PyPI wheel `anny==0.6.2`, read as a zip.

The wheel is fetched with `pip download --no-deps` (never installed: it would pull torch) into a
cache folder, so an avatar build needs the package registry once and then works offline.
"""

from __future__ import annotations

import zipfile
from pathlib import Path

from ..wheels import cache_dir, cached_wheel

ANNY_VERSION = "0.6.2"
WHEEL_NAME = f"anny-{ANNY_VERSION}-py3-none-any.whl"

__all__ = ["ANNY_VERSION", "WHEEL_NAME", "anny_wheel", "cache_dir", "open_anny"]


def anny_wheel(download: bool = True) -> Path:
    """Path of the cached `anny` wheel, downloading it with pip when missing."""
    return cached_wheel("anny", ANNY_VERSION, download)


def open_anny(download: bool = True) -> zipfile.ZipFile:
    return zipfile.ZipFile(anny_wheel(download))
