"""Flask server: the API, the web player, and video export jobs. Wires the engine (converter)."""

from .app import close_app, create_app

__all__ = ["close_app", "create_app"]
