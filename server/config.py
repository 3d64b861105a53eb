"""Server settings: defaults <- environment variables (MMS_PLAYER_<KEY>) <- create_app(config)."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from pathlib import Path

from converter.limits import MAX_FPS

ROOT = Path(__file__).resolve().parent.parent


@dataclass(frozen=True)
class ServerConfig:
    dictionary: str | list[str] | None = None  # folder(s), stacked first match wins; None = built-in stack
    web_dist: str = str(ROOT / "web" / "dist")  # the web build (npm run build)
    render_page: str | None = None  # the video render page; None = <web_dist>/render.html
    # Request limits (a request beyond them gets a 4xx, never touches the engine).
    max_request_bytes: int = 1_000_000
    max_rows: int = 2_000
    max_duration: float = 600.0  # seconds of signing per request
    max_fps: float = MAX_FPS  # converter/limits.py: the one frame-rate limit (a server may set less)
    compute_workers: int = 4  # realisations running at once
    compute_queue: int = 32  # waiting beyond the running ones -> 503
    compute_timeout: float = 60.0  # seconds a realisation may take before the request gets a 503
    # Video export.
    work_dir: str | None = None  # None: a folder of this process under $TMP/mms-player-video-<uid>/
    video_workers: int = 1  # concurrent exports (one browser each)
    video_queue: int = 8  # queued exports beyond the running ones -> 429
    video_timeout: float = 900.0  # seconds per export job
    video_retries: int = 1  # a job whose browser crashed is retried this often on a fresh browser
    video_route: str = "auto"  # "webcodecs", "ffmpeg" or "auto" (the measured faster: see docs/video.md)
    video_max_side: int = 3840  # pixels, either side
    video_max_frames: int = 36_000
    video_keep_jobs: int = 50  # finished jobs kept (with their files); older ones are deleted
    redis_url: str | None = None  # redis://HOST:PORT/DB: video jobs go to RQ workers (pip install '.[queue]')
    cors_origins: str = "*"

    @classmethod
    def from_sources(cls, overrides: Mapping[str, object] | None = None,
                     environ: Mapping[str, str] | None = None) -> ServerConfig:
        """Defaults <- env MMS_PLAYER_<KEY> <- overrides. Unknown override keys are an error (typos)."""
        environ = os.environ if environ is None else environ
        config = cls()
        for f in fields(cls):
            raw = environ.get(f"MMS_PLAYER_{f.name.upper()}")
            if raw is not None and raw != "":
                config = replace(config, **{f.name: _coerce(f.name, raw, getattr(config, f.name))})
        overrides = dict(overrides or {})
        unknown = sorted(set(overrides) - {f.name for f in fields(cls)})
        if unknown:
            raise ValueError(f"unknown server config keys: {', '.join(unknown)}")
        for key, value in overrides.items():
            default = getattr(cls(), key)
            if value is not None and isinstance(value, str) and not isinstance(default, str | None):
                value = _coerce(key, value, default)
            config = replace(config, **{key: str(value) if isinstance(value, Path) else value})
        return config

    @property
    def work_path(self) -> Path:
        """Where video files go. The default is per process, so two servers never clean up each other."""
        return Path(self.work_dir) if self.work_dir else default_work_root() / f"pid-{os.getpid()}"

    @property
    def render_page_path(self) -> Path:
        return Path(self.render_page) if self.render_page else Path(self.web_dist) / "render.html"


def default_work_root() -> Path:
    return Path(tempfile.gettempdir()) / f"mms-player-video-{os.getuid()}"


def _coerce(name: str, raw: str, default: object) -> object:
    try:
        if isinstance(default, bool):
            return raw.strip().lower() in ("1", "true", "yes", "on")
        if isinstance(default, int):
            return int(raw)
        if isinstance(default, float):
            return float(raw)
    except ValueError as exc:
        raise ValueError(f"server config {name}: {raw!r} is not a number") from exc
    return raw
