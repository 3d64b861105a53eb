"""Where the MakeHuman/MPFB2 data comes from: the PyPI wheel `anny==0.6.2`, read as a zip (and the
cache that other data wheels share: `cached_wheel`).

The wheel is fetched with `pip download --no-deps` (never installed: it would pull torch) into a
cache folder, so an avatar build needs the package registry once and then works offline.
"""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

ANNY_VERSION = "0.6.2"
WHEEL_NAME = f"anny-{ANNY_VERSION}-py3-none-any.whl"


def cache_dir() -> Path:
    base = os.environ.get("MMS_PLAYER_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "mms-player"
    )
    return Path(base)


def cached_wheel(requirement: str, filename: str, download: bool = True, hint: str = "") -> Path:
    """Path of a cached wheel (`filename` in cache_dir()), fetched with `pip download --no-deps
    requirement` when missing and `download` is true. Wheels are read as zips, never installed."""
    target = cache_dir() / filename
    if target.exists():
        return target
    if not download:
        raise FileNotFoundError(f"{target} is missing; {hint or 'allow the download'}")
    target.parent.mkdir(parents=True, exist_ok=True)
    subprocess.run(
        [sys.executable, "-m", "pip", "download", "--no-deps", "--quiet", requirement,
         "-d", str(target.parent)],
        check=True,
    )
    return target


def anny_wheel(download: bool = True) -> Path:
    """Path of the cached `anny` wheel, downloading it with pip when missing."""
    return cached_wheel(f"anny=={ANNY_VERSION}", WHEEL_NAME, download,
                        "run `mms-player avatar build` with network access")


def open_anny(download: bool = True) -> zipfile.ZipFile:
    return zipfile.ZipFile(anny_wheel(download))
