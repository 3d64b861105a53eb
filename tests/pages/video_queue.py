"""Real processes for the video-queue tests and benchmark: a redis-server on a free port (no
persistence), `mms-player worker` and `mms-player serve --redis` subprocesses."""

from __future__ import annotations

import contextlib
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PAGE = Path(__file__).with_name("video_render.html")


def redis_server_exe() -> str | None:
    return shutil.which("redis-server") or ("/usr/bin/redis-server" if Path("/usr/bin/redis-server").is_file()
                                            else None)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def redis_server(folder: Path) -> Iterator[str]:
    """A redis-server on 127.0.0.1 and a free port, `--save ''` (nothing on disk); yields its URL."""
    exe = redis_server_exe()
    assert exe, "redis-server is not installed"
    port = free_port()
    cmd = [exe, "--port", str(port), "--bind", "127.0.0.1", "--save", "", "--appendonly", "no",
           "--dir", str(folder)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        from redis import Redis

        client = Redis(port=port)
        end = time.time() + 20
        while True:
            try:
                client.ping()
                break
            except Exception:  # noqa: BLE001 - not up yet
                if time.time() > end or proc.poll() is not None:
                    raise
                time.sleep(0.05)
        client.close()
        yield f"redis://127.0.0.1:{port}/0"
    finally:
        proc.terminate()
        proc.wait(timeout=20)


def _env(**extra: str) -> dict[str, str]:
    return {**os.environ, "MMS_PLAYER_RENDER_PAGE": str(PAGE), "PYTHONUNBUFFERED": "1", **extra}


class Worker:
    """`mms-player worker` in its own process (log in `log`)."""

    def __init__(self, redis_url: str, work_dir: Path, name: str, log: Path, abandon_after: int = 6,
                 render_page: Path | None = PAGE) -> None:
        self.name = name
        self.log = log
        env = _env() if render_page else {k: v for k, v in _env().items() if k != "MMS_PLAYER_RENDER_PAGE"}
        self._out = open(log, "wb")
        self.proc = subprocess.Popen([sys.executable, "-m", "mms_player.cli", "worker", "--redis", redis_url,
                                      "--work-dir", str(work_dir), "--name", name,
                                      "--abandon-after", str(abandon_after)],
                                     cwd=ROOT, env=env, stdout=self._out, stderr=subprocess.STDOUT)

    @property
    def pid(self) -> int:
        return self.proc.pid

    def descendants(self) -> list[int]:
        """Every live process under this worker (its Playwright driver, Chromium and Chromium's children)."""
        from server.video.browsers import _processes, _tree

        return _tree(_processes(), [self.pid])[1:]

    def kill(self) -> None:
        self.proc.send_signal(signal.SIGKILL)
        self.proc.wait(timeout=20)

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()  # RQ's warm shutdown: the current job finishes, then it exits
            try:
                self.proc.wait(timeout=60)
            except subprocess.TimeoutExpired:
                self.kill()
        self._out.close()


class Server:
    """`mms-player serve --redis URL --port 0` in its own process; `url` once it answers."""

    def __init__(self, redis_url: str, work_dir: Path) -> None:
        self.proc = subprocess.Popen([sys.executable, "-m", "mms_player.cli", "serve", "--port", "0",
                                      "--redis", redis_url, "--work-dir", str(work_dir)],
                                     cwd=ROOT, env=_env(), stderr=subprocess.PIPE, text=True)
        line = self.proc.stderr.readline()
        match = re.search(r"http://127\.0\.0\.1:(\d+)/", line)
        assert match, line
        self.url = f"http://127.0.0.1:{match.group(1)}"

    def kill(self) -> None:
        self.proc.send_signal(signal.SIGKILL)
        self.proc.wait(timeout=20)
        self.proc.stderr.close()

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            self.proc.wait(timeout=30)
        if not self.proc.stderr.closed:
            self.proc.stderr.close()


def alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def survivors(pids: list[int], grace: float = 10.0) -> list[int]:
    end = time.time() + grace
    while True:
        left = [p for p in pids if alive(p)]
        if not left or time.time() > end:
            return left
        time.sleep(0.1)
