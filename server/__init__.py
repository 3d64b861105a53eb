"""Flask server: the API, the web player, and video export jobs. Wires the engine (converter)."""
