"""Shared fixtures: the optional ../shared folder, and one headless Chromium for the session."""

from __future__ import annotations

import contextlib
import functools
import http.server
import sys
import threading
from collections.abc import Iterator
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SHARED = ROOT.parent / "shared"


def load_bench(name: str):
    """A benchmark script of bench/ as a module (tests hold the engine to the bench's own measures)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(name, ROOT / "bench" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # dataclasses look their module up while the script runs
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="session")
def shared_dir() -> Path:
    """The workplace's shared folder (upstream examples and reference outputs); skip when absent."""
    if not (SHARED / "mms-examples").is_dir():
        pytest.skip("../shared is not present")
    return SHARED


@pytest.fixture(scope="session")
def spoken_to_signed_wheel():
    """The spoken-to-signed 0.4.0 wheel as a zip (cached; pip-downloaded once). Skips only when the
    registry cannot be reached."""
    from converter.dictionary.fingerspelling import wheel_path
    from tests.wheels import open_wheel_or_skip

    with open_wheel_or_skip(wheel_path, "spoken-to-signed") as z:
        yield z


@pytest.fixture(scope="session")
def browser():
    """One headless Chromium (Debian's when installed) for every browser test of the session."""
    sync_api = pytest.importorskip("playwright.sync_api")
    from server.browser import launch_chromium

    with sync_api.sync_playwright() as pw:
        b = launch_chromium(pw)
        yield _TestBrowser(b)
        b.close()


class _TestBrowser:
    """The browser, whose pages and contexts ignore a page's Content-Security-Policy unless asked
    (`bypass_csp=False`): Playwright evaluates string predicates (`wait_for_function("...")`) with
    eval, which the editor's strict policy forbids. tests/test_web_csp.py loads the editor with the
    policy enforced."""

    def __init__(self, browser) -> None:
        self._browser = browser

    def __getattr__(self, name: str):
        return getattr(self._browser, name)

    def new_page(self, **kwargs):
        kwargs.setdefault("bypass_csp", True)
        return self._browser.new_page(**kwargs)

    def new_context(self, **kwargs):
        kwargs.setdefault("bypass_csp", True)
        return self._browser.new_context(**kwargs)


@contextlib.contextmanager
def serve_folder(folder: Path | str) -> Iterator[str]:
    """Serve `folder` over http://127.0.0.1:<free port>/ in a thread; yields the base URL."""
    handler = functools.partial(_QuietHandler, directory=str(folder))
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{httpd.server_address[1]}"
    finally:
        httpd.shutdown()


@pytest.fixture(scope="session")
def static_server():
    """Serves the repository root over http://127.0.0.1:<port>/ (for pages that need no API)."""
    with serve_folder(ROOT) as url:
        yield url


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    extensions_map = {**http.server.SimpleHTTPRequestHandler.extensions_map, ".js": "text/javascript",
                      ".mjs": "text/javascript", ".glb": "model/gltf-binary", ".csv": "text/csv"}

    def log_message(self, *args) -> None:
        pass
