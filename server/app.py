"""The Flask app factory: create_app(config) -> app with the API, the web player and video export."""

from __future__ import annotations

import atexit
from collections.abc import Mapping

from flask import Flask

from . import api, web
from .compression import install_compression
from .compute import ComputePool
from .config import ServerConfig
from .cors import install_cors
from .engine import Engine
from .errors import install_error_handlers
from .guard import install_guard
from .state import ServerState
from .video import routes as video_routes
from .video.jobs import prune_dead_instances
from .video.service import prepare_work_dir


def create_app(config: Mapping[str, object] | None = None) -> Flask:
    """The app. `config` keys are ServerConfig fields (env MMS_PLAYER_<KEY> fills in the rest).

    The dictionary and the avatar are loaded here, once; a bad dictionary path raises DictionaryError.
    """
    settings = ServerConfig.from_sources(config)
    app = Flask(__name__, static_folder=None)
    app.config["MAX_CONTENT_LENGTH"] = settings.max_request_bytes
    app.config["MAX_FORM_MEMORY_SIZE"] = settings.max_request_bytes
    app.config["MAX_FORM_PARTS"] = 20
    app.json.sort_keys = False
    if settings.work_dir is None:
        prune_dead_instances(settings.work_path.parent)
    prepare_work_dir(settings)
    engine = Engine(settings)
    pool = ComputePool(settings.compute_workers, settings.compute_queue, settings.compute_timeout,
                       context=engine)
    s = ServerState(config=settings, engine=engine, compute=pool)
    app.extensions["mms_player"] = s
    atexit.register(s.close)
    install_error_handlers(app)
    install_cors(app, settings.cors_origins, settings.allowed_origins)
    install_guard(app, settings)
    install_compression(app)  # brotli/gzip answers (server/compression.py)
    app.register_blueprint(video_routes.bp)  # before api: /api/video beats the API's catch-all
    app.register_blueprint(api.bp)
    app.register_blueprint(web.bp)
    return app


def close_app(app: Flask) -> None:
    """Stop the app's workers and browsers (tests, the CLI)."""
    app.extensions["mms_player"].close()
