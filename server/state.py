"""What the app holds for its lifetime: config, engine (dictionary + avatar), compute pool, video runner."""

from __future__ import annotations

from dataclasses import dataclass

from flask import current_app

from .compute import ComputePool
from .config import ServerConfig
from .engine import Engine


@dataclass
class ServerState:
    config: ServerConfig
    engine: Engine
    compute: ComputePool
    video: object | None = None  # a server.video.jobs.JobRunner, started on first use

    def close(self) -> None:
        self.compute.close()  # first: its processes hold nothing the video runner waits for
        if self.video is not None:
            self.video.close()


def state() -> ServerState:
    return current_app.extensions["mms_player"]
