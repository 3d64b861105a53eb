"""One headless Chromium per export worker, reused between jobs and relaunched when it dies.

Playwright's sync API belongs to the thread that started it, so each worker thread owns one
BrowserSession. Each browser carries a marker switch on its command line so the session can find
its process (to kill a hung browser, and for tests to prove no process outlives it), and a switch
naming its owner process, so a browser whose owner was killed is found and killed (reap_orphans).
"""

from __future__ import annotations

import os
import signal
import uuid
from pathlib import Path

from ..browser import launch_chromium

MARKER = "--mms-player-session"
OWNER = "--mms-player-owner"


def _owner_switch(pid: int) -> str | None:
    start = _start_time(pid)
    return None if start is None else f"{OWNER}={pid}:{start}"


class BrowserSession:
    def __init__(self) -> None:
        self.marker = f"{MARKER}={uuid.uuid4().hex}"
        self.owner = _owner_switch(os.getpid())
        self._pw = None
        self._browser = None
        self.launches = 0
        self.cache: dict = {}  # what users keep per browser (capture's open render page); cleared with it

    def browser(self):
        """The live browser, launching (again) when there is none or it crashed."""
        if self._browser is not None and not self._browser.is_connected():
            self.discard()
        if self._browser is None:
            if self._pw is None:
                from playwright.sync_api import sync_playwright

                self._pw = sync_playwright().start()
            switches = [self.marker, self.owner] if self.owner else [self.marker]
            self._browser = launch_chromium(self._pw, args=switches)
            self.launches += 1
        return self._browser

    def browser_if_any(self):
        """The browser launched last (maybe dead), or None; never launches one."""
        return self._browser

    def pids(self) -> list[int]:
        """This session's Chromium main process and all its descendants (alive now)."""
        return browser_processes(self.marker)

    def kill(self) -> None:
        """SIGKILL the browser's processes (a hung page); safe from any thread."""
        for pid in self.pids():
            try:
                os.kill(pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass

    def discard(self) -> None:
        """Forget the browser, closing it if it still answers and killing whatever is left."""
        browser, self._browser = self._browser, None
        self.cache.clear()  # its pages went with the browser
        if browser is not None:
            try:
                browser.close()
            except Exception:  # noqa: BLE001 - a dead browser cannot be closed politely
                pass
        self.kill()

    def close(self) -> None:
        self.discard()
        if self._pw is not None:
            try:
                self._pw.stop()
            except Exception:  # noqa: BLE001
                pass
            self._pw = None


def _start_time(pid: int) -> str | None:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[19]
    except (OSError, IndexError):
        return None


def _ppid(pid: int) -> int | None:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = stat.rsplit(")", 1)[1].split()
    return None if fields[0] == "Z" else int(fields[1])  # zombies are dead already


def _processes() -> dict[int, tuple[int, list[bytes]]]:
    """pid -> (parent pid, command line) of every live process."""
    procs: dict[int, tuple[int, list[bytes]]] = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        pid = int(entry)
        parent = _ppid(pid)
        if parent is None:
            continue
        try:
            procs[pid] = (parent, Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0"))
        except OSError:
            continue
    return procs


def _tree(procs: dict[int, tuple[int, list[bytes]]], roots: list[int]) -> list[int]:
    found = list(roots)
    frontier = set(roots)
    while frontier:
        frontier = {pid for pid, (parent, _) in procs.items() if parent in frontier and pid not in found}
        found.extend(sorted(frontier))
    return found


def browser_processes(marker: str) -> list[int]:
    """Live processes of the browser launched with `marker`: its main process, then descendants."""
    procs = _processes()
    return _tree(procs, [pid for pid, (_, cmd) in procs.items() if marker.encode() in cmd])


def reap_orphans() -> list[int]:
    """SIGKILL the browsers (and their processes) whose owner process is gone -> the pids killed."""
    procs = _processes()
    roots = []
    for pid, (_, cmd) in procs.items():
        for arg in cmd:
            if arg.startswith(OWNER.encode() + b"="):
                owner, _, start = arg.decode("ascii", "replace").split("=", 1)[1].partition(":")
                if owner.isdigit() and _start_time(int(owner)) != start:
                    roots.append(pid)
    victims = _tree(procs, roots)
    for pid in victims:
        try:
            os.kill(pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
    return victims
