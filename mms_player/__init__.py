"""Application layer: the `mms-player` command line wires the engine (converter) and the server."""
