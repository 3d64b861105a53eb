"""What a video export is asked for, and the arithmetic of sizes, frames and chunks."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, replace

from converter.cameras import DEFAULT_CAMERA

ROUTES = ("webcodecs", "ffmpeg")
MAX_CHUNKS = 64  # frame ranges one export may be split into
MIN_CHUNK_SECONDS = 2.0  # the runner's own choice never makes chunks shorter (each pays a page load)


@dataclass(frozen=True)
class RenderRequest:
    """One export: the animation the server made (a GLB the render page plays) and how to film it."""

    animation: bytes  # the animation GLB (POST /api/realize?format=glb of the job's MMS)
    duration: float  # seconds (the GLB's extras.duration)
    width: int
    height: int
    fps: int = 60
    subtitles: bool = False
    camera: str = DEFAULT_CAMERA
    route: str = "auto"  # "webcodecs", "ffmpeg", or "auto" (decided in the page: capture.choose_route)
    rows: tuple = ()  # the GLB's rows (row, gloss, start, end, hold): the WebVTT cues
    chunks: int = 0  # frame ranges rendered in parallel; 0 = the runner's choice
    options: dict = field(default_factory=dict)  # extra options of the page's load() (test pages)

    @property
    def frames(self) -> int:
        return frame_count(self.duration, self.fps)

    def to_dict(self) -> dict:
        """JSON-able, without the animation (it travels as a file beside the job)."""
        data = asdict(replace(self, animation=b""))
        del data["animation"]
        data["rows"] = list(self.rows)
        return data

    @classmethod
    def from_dict(cls, data: dict, animation: bytes) -> RenderRequest:
        return cls(animation=animation, **{**data, "rows": tuple(data.get("rows") or ())})


def output_size(res_x: int, res_y: int, pct: float) -> tuple[int, int]:
    """res scaled by render-size-pct (upstream's Blender setting), rounded to even numbers for 4:2:0 video."""
    def even(v: float) -> int:
        return max(2, int(round(v * pct / 100.0 / 2.0)) * 2)

    return even(res_x), even(res_y)


def frame_count(duration: float, fps: float) -> int:
    """Frames k = 0..n-1 at k / fps; the video lasts n / fps, the animation's duration to within a frame."""
    return max(1, math.ceil(duration * fps - 1e-6))


def chunk_ranges(frames: int, chunks: int) -> list[tuple[int, int]]:
    """`frames` split into `chunks` contiguous ranges [start, end) whose lengths differ by at most one."""
    n = max(1, min(chunks, frames))
    return [(k * frames // n, (k + 1) * frames // n) for k in range(n)]


def default_chunks(frames: int, fps: float, workers: int) -> int:
    """The runner's choice: one chunk per worker, none shorter than MIN_CHUNK_SECONDS."""
    longest = max(1, int(frames // max(1.0, MIN_CHUNK_SECONDS * fps)))
    return max(1, min(workers, longest, MAX_CHUNKS))
