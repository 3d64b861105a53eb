"""The work folder of the embedded runner, shared by every web process of one server.

Several web processes (gunicorn workers) each run their own embedded runner, and a request for a
job may reach any of them. So each job's status lives in `<id>.json` beside its files (rewritten
atomically on every change) with its owner process, and a cancel from another process is the file
`<id>.cancel`, which the owner polls with the job's progress. A job whose owner died is reported
failed; a finished job's files survive restarts until pruned.
"""

from __future__ import annotations

import json
import os
import shutil
import socket
import uuid
from pathlib import Path

HOST = socket.gethostname()
_SUFFIXES = (".mp4", ".vtt", ".json", ".cancel", ".part", ".concat")


def _start_time(pid: int) -> str | None:
    """The process's start time in clock ticks since boot (tells a reused pid from the original)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[19]
    except (OSError, IndexError):
        return None


def this_owner() -> dict:
    return {"host": HOST, "pid": os.getpid(), "start": _start_time(os.getpid())}


def owner_alive(owner: dict | None) -> bool:
    """False when the owner was a process on this machine that is gone; True when unknowable."""
    if not owner or owner.get("host") != HOST:
        return owner is not None
    return _start_time(int(owner.get("pid", -1))) == owner.get("start")


def write_atomically(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex[:8]}.part")
    tmp.write_bytes(data)
    os.replace(tmp, path)


class JobFiles:
    def __init__(self, work_dir: Path) -> None:
        self.dir = Path(work_dir)

    def paths(self, job_id: str) -> dict[str, Path]:
        return {"mp4": self.dir / f"{job_id}.mp4", "vtt": self.dir / f"{job_id}.vtt"}

    def chunk_dir(self, job_id: str) -> Path:
        return self.dir / f".{job_id}.chunks"

    def publish(self, status: dict) -> None:
        write_atomically(self.dir / f"{status['id']}.json",
                         json.dumps({**status, "owner": this_owner()}).encode("utf-8"))

    def read(self, job_id: str) -> dict | None:
        """The status another process published; a job whose owner is gone is reported failed."""
        try:
            status = json.loads((self.dir / f"{job_id}.json").read_text("utf-8"))
        except (OSError, ValueError):
            return None
        owner = status.pop("owner", None)
        if status.get("state") not in ("done", "failed", "cancelled") and not owner_alive(owner):
            status.update(state="failed", error="the server process running this export stopped")
        return status

    def request_cancel(self, job_id: str) -> None:
        (self.dir / f"{job_id}.cancel").touch()

    def cancel_requested(self, job_id: str) -> bool:
        return (self.dir / f"{job_id}.cancel").exists()

    def remove(self, job_id: str, keep_status: bool = False) -> None:
        """The job's files (and its status, unless `keep_status`)."""
        for path in self.paths(job_id).values():
            path.unlink(missing_ok=True)
        (self.dir / f"{job_id}.cancel").unlink(missing_ok=True)
        self.remove_chunks(job_id)
        if not keep_status:
            (self.dir / f"{job_id}.json").unlink(missing_ok=True)

    def remove_chunks(self, job_id: str) -> None:
        shutil.rmtree(self.chunk_dir(job_id), ignore_errors=True)

    def finished(self) -> list[dict]:
        """Statuses of finished jobs, oldest first."""
        done = []
        for path in self.dir.glob("*.json"):
            status = self.read(path.stem)
            if status and status.get("state") in ("done", "failed", "cancelled"):
                done.append(status)
        return sorted(done, key=lambda s: s.get("finished") or 0.0)

    def clean(self) -> None:
        """At start: drop everything no live process or finished job owns (partial files above all).

        Kept: the files of jobs whose owner is alive (another web process of this server) and of
        jobs that finished done with their MP4 in place. Files that are not ours are left alone.
        """
        self.dir.mkdir(parents=True, exist_ok=True)
        keep: set[str] = set()
        for path in self.dir.glob("*.json"):
            try:
                status = json.loads(path.read_text("utf-8"))
            except (OSError, ValueError):
                path.unlink(missing_ok=True)
                continue
            job_id = path.stem
            done = status.get("state") == "done" and self.paths(job_id)["mp4"].is_file()
            if owner_alive(status.get("owner")) or done:
                keep.add(job_id)
            else:
                self.remove(job_id)
        for path in self.dir.iterdir():
            job_id = path.name.lstrip(".").split(".", 1)[0]
            if job_id in keep:
                continue
            if path.is_dir() and path.name.endswith(".chunks"):
                shutil.rmtree(path, ignore_errors=True)
            elif path.is_file() and path.suffix in _SUFFIXES:
                path.unlink(missing_ok=True)

    def prune(self, keep_jobs: int) -> None:
        """Keep the newest `keep_jobs` finished jobs; delete older ones with their files."""
        done = self.finished()
        for status in done[: max(0, len(done) - keep_jobs)]:
            self.remove(status["id"])
