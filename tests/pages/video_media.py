"""Helpers for the video tests: probe an MP4 (ffprobe), hash its decoded frames, wait for a job."""

from __future__ import annotations

import hashlib
import json
import shutil
import subprocess
import time
from pathlib import Path


def ffprobe(path: Path) -> dict:
    """codec, size, fps, duration and frame count of the first video stream."""
    out = subprocess.run([shutil.which("ffprobe") or "ffprobe", "-v", "error", "-select_streams", "v:0",
                          "-count_frames", "-show_entries",
                          "stream=codec_name,width,height,r_frame_rate,nb_read_frames,duration,pix_fmt",
                          "-show_entries", "format=duration", "-of", "json", str(path)],
                         capture_output=True, text=True, check=True).stdout
    data = json.loads(out)
    s = data["streams"][0]
    num, den = s["r_frame_rate"].split("/")
    return {"codec": s["codec_name"], "width": s["width"], "height": s["height"],
            "fps": float(num) / float(den), "frames": int(s["nb_read_frames"]),
            "duration": float(data["format"]["duration"]), "pix_fmt": s.get("pix_fmt")}


def decoded_frames(path: Path) -> bytes:
    """Every frame decoded to RGB24, concatenated."""
    cmd = ["ffmpeg", "-v", "error", "-i", str(path), "-f", "rawvideo", "-pix_fmt", "rgb24", "-"]
    return subprocess.run(cmd, capture_output=True, check=True).stdout


def frame_hashes(path: Path, width: int, height: int) -> list[str]:
    """SHA-256 of every decoded frame (RGB24)."""
    raw = decoded_frames(path)
    size = width * height * 3
    assert len(raw) % size == 0
    return [hashlib.sha256(raw[k:k + size]).hexdigest() for k in range(0, len(raw), size)]


def wait_for_job(client, job_id: str, timeout: float = 120.0) -> dict:
    """Poll GET /api/video/<id> (a Flask test client) until the job finishes."""
    end = time.time() + timeout
    while time.time() < end:
        status = client.get(f"/api/video/{job_id}").get_json()
        if status["state"] in ("done", "failed", "cancelled"):
            return status
        time.sleep(0.1)
    raise AssertionError(f"video job {job_id} did not finish in {timeout} s")


def animation_glb(duration: float, rows: list[dict] | None = None) -> bytes:
    """A minimal animation GLB (no channels) whose extras carry `duration` and `rows`, as the server's
    writer puts them: what the test render page reads."""
    import struct

    rows = rows if rows is not None else [{"row": 1, "gloss": "TEST", "start": 0.0, "end": duration}]
    doc = {"asset": {"version": "2.0"},
           "animations": [{"channels": [], "samplers": [], "extras": {"rows": rows, "duration": duration}}]}
    body = json.dumps(doc).encode("utf-8")
    body += b" " * (-len(body) % 4)
    header = struct.pack("<III", 0x46546C67, 2, 12 + 8 + len(body))
    return header + struct.pack("<II", len(body), 0x4E4F534A) + body


def page_request(duration: float, **kwargs):
    """A RenderRequest on the test render page's terms (a GLB with only extras)."""
    from server.video.spec import RenderRequest

    kwargs.setdefault("width", 160)
    kwargs.setdefault("height", 284)
    kwargs.setdefault("fps", 10)
    return RenderRequest(animation=animation_glb(duration), duration=duration, **kwargs)
