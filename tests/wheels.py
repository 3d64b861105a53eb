"""Data wheels for tests: cached, pip-downloaded once; a test skips only when the registry is unreachable."""

from __future__ import annotations

import subprocess
import zipfile
from collections.abc import Callable
from pathlib import Path

import pytest


def open_wheel_or_skip(fetch: Callable[..., Path], what: str) -> zipfile.ZipFile:
    """fetch(download=True) -> the wheel's path, opened as a zip; pytest.skip when it cannot be had."""
    try:
        path = fetch(download=True)
    except (subprocess.CalledProcessError, OSError) as exc:
        pytest.skip(f"the {what} wheel is not cached and pip cannot download it: {exc}")
    return zipfile.ZipFile(path)
