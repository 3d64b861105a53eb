"""A chunk of an export (frames [start, end) into one MP4 segment) and the join of the segments.

Each segment starts on a key frame with timestamps from 0 and lasts exactly (end - start) / fps, so
ffmpeg's concat demuxer can join them without re-encoding (`-c copy`): the joined file has every
frame once, at k / fps. Both steps write a temp file and rename it into place only when it holds
the frames it must, so a file that exists is whole.
"""

from __future__ import annotations

import os
import subprocess
import threading
import time
import uuid
from collections.abc import Callable
from pathlib import Path

from .browsers import BrowserSession
from .capture import RenderError, RenderOutcome, ffmpeg_exe, render_mp4
from .mp4 import Mp4Error, video_track
from .spec import RenderRequest

KILL_GRACE = 10.0  # seconds past the deadline before a hung browser is killed


def temp_beside(path: Path) -> Path:
    return path.with_name(f".{path.name}.{uuid.uuid4().hex[:8]}.part")


def frames_in(path: Path) -> int:
    try:
        return video_track(path).frames
    except (OSError, Mp4Error):
        return -1


def render_segment(session: BrowserSession, app, request: RenderRequest, start: int, end: int, out: Path,
                   deadline: float, progress: Callable[[int, int], bool]) -> RenderOutcome:
    """One attempt at frames [start, end) into `out`. `progress(done, total)` returns False to stop
    (CancelledError); past `deadline` + KILL_GRACE a page that stopped reporting is killed."""
    tmp = temp_beside(out)
    watchdog = threading.Timer(max(0.0, deadline - time.time()) + KILL_GRACE, session.kill)
    watchdog.daemon = True
    watchdog.start()
    try:
        outcome = render_mp4(session, app, request, tmp, progress, start, end)
        got = frames_in(tmp)
        if got != end - start:
            raise RenderError(f"the encoder wrote {max(got, 0)} frames of {end - start}")
        os.replace(tmp, out)
        return outcome
    finally:
        watchdog.cancel()
        tmp.unlink(missing_ok=True)


def join_segments(segments: list[Path], out: Path, frames: int) -> float:
    """The segments, in order, as one MP4 at `out` (stream copy; one segment is moved); -> seconds."""
    t0 = time.perf_counter()
    if len(segments) == 1:
        if frames_in(segments[0]) != frames:
            raise RenderError(f"the video has {max(frames_in(segments[0]), 0)} frames, not {frames}")
        os.replace(segments[0], out)
        return time.perf_counter() - t0
    tmp = temp_beside(out)
    listing = out.with_name(f".{out.name}.{uuid.uuid4().hex[:8]}.concat")
    try:
        # The concat demuxer's list: one `file` line per segment, quotes escaped as its docs say.
        listing.write_text("".join("file '{}'\n".format(str(p.resolve()).replace("'", "'\\''"))
                                   for p in segments), encoding="utf-8")
        cmd = [ffmpeg_exe(), "-hide_banner", "-loglevel", "error", "-y", "-f", "concat", "-safe", "0",
               "-i", str(listing), "-map", "0:v", "-c", "copy", "-movflags", "+faststart",
               "-fflags", "+bitexact", "-f", "mp4", str(tmp)]
        proc = subprocess.run(cmd, stdin=subprocess.DEVNULL, capture_output=True, text=True)
        if proc.returncode != 0:
            raise RenderError(f"joining the chunks failed: {proc.stderr.strip()[:300]}")
        got = frames_in(tmp)
        if got != frames:
            raise RenderError(f"the joined video has {max(got, 0)} frames, not {frames}")
        os.replace(tmp, out)
    finally:
        tmp.unlink(missing_ok=True)
        listing.unlink(missing_ok=True)
    return time.perf_counter() - t0
