"""Server settings: defaults <- environment variables (MMS_PLAYER_<KEY>) <- create_app(config)."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from pathlib import Path

from converter.limits import MAX_FPS

ROOT = Path(__file__).resolve().parent.parent
SERVER_PID_ENV = "MMS_PLAYER_SERVER_PID"  # set by `mms-player serve` for its worker processes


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
    # Output per request: frames x joints of the motion, checked from the plan before realising (a 60 s
    # MMS at 60 fps on the built-in 53-joint skeleton is 190,800; the default allows about 3 minutes).
    max_output_values: int = 600_000
    row_cache_bytes: int = 32 * 2**20  # per compute worker: rows realised before (the next edit reuses them)
    compute_workers: int = 2  # realisations running at once (worker processes) per server process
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
    # Who may call what (docs/api.md, "Access"). Reading routes: CORS for these origins ("*" = any site,
    # so the widget embeds anywhere). Job routes (POST/DELETE /api/video): this server's own origin plus
    # these (comma-separated; "*" = any), an optional API key, and a per-client rate.
    cors_origins: str = "*"
    allowed_origins: str = ""
    api_key: str = ""
    job_rate: int = 20  # video jobs one client (address) may start per job_rate_window; 0 = no limit
    job_rate_window: float = 600.0
    # HTTP serving (mms-player serve): a request (headers and body) must arrive within read_timeout
    # seconds; an idle kept-alive connection is closed after keepalive seconds.
    read_timeout: float = 30.0
    keepalive: float = 5.0
    http_workers: int = 2  # server processes (each with its threads and compute workers)
    http_threads: int = 8  # requests at once per server process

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
        """Where video files go. The default is per server, so two servers never clean up each other: the
        process's own folder, or its master's when it is one of several worker processes of a server
        (they share one folder so each answers for the others' jobs; MMS_PLAYER_SERVER_PID names it)."""
        if self.work_dir:
            return Path(self.work_dir)
        return default_work_root() / f"pid-{os.environ.get(SERVER_PID_ENV) or os.getpid()}"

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
