"""Launching headless Chromium through Playwright: Debian's `chromium` when present, else Playwright's own."""

from __future__ import annotations

import os
import shutil

CHROMIUM_ARGS = (
    "--no-sandbox",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-dev-shm-usage",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--ignore-gpu-blocklist",
)


def chromium_executable() -> str | None:
    """The system Chromium to use (env MMS_PLAYER_CHROMIUM, then `chromium` on PATH); None = Playwright's."""
    explicit = os.environ.get("MMS_PLAYER_CHROMIUM")
    if explicit:
        return explicit
    for name in ("chromium", "chromium-browser"):
        path = shutil.which(name)
        if path:
            return path
    return None


def launch_chromium(playwright, **kwargs):
    """A headless Chromium `Browser` from a started `sync_playwright()` (or async) instance."""
    args = list(CHROMIUM_ARGS) + list(kwargs.pop("args", ()))
    exe = chromium_executable()
    return playwright.chromium.launch(headless=True, executable_path=exe, args=args, **kwargs)
