"""What a video export is asked for, and the arithmetic of sizes and frames."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

ROUTES = ("webcodecs", "ffmpeg")
CAMERAS = ("front", "three-quarter", "side", "hands")  # the render page's presets (web/src/player/cameras.js)


@dataclass(frozen=True)
class RenderRequest:
    mms: str
    width: int
    height: int
    fps: int = 60
    subtitles: bool = False
    camera: str = "front"
    route: str = "auto"  # "webcodecs", "ffmpeg", or "auto" (decided in the page: capture.choose_route)
    options: dict = field(default_factory=dict)  # realisation options the render page passes to /api/realize

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> RenderRequest:
        return cls(**data)


def output_size(res_x: int, res_y: int, pct: float) -> tuple[int, int]:
    """res scaled by render-size-pct (upstream's Blender setting), rounded to even numbers for 4:2:0 video."""
    def even(v: float) -> int:
        return max(2, int(round(v * pct / 100.0 / 2.0)) * 2)

    return even(res_x), even(res_y)


def frame_count(duration: float, fps: float) -> int:
    """Frames k = 0..n-1 at k / fps; the video lasts n / fps, the animation's duration to within a frame."""
    return max(1, math.ceil(duration * fps - 1e-6))
