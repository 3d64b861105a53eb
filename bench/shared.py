"""Where the benchmarks find upstream's examples and reference outputs: the folder given on the
command line, else `../shared` beside the checkout (a folder holding mms-examples/ and
reference/upstream/). Without it a benchmark stops with a one-line reason, not a trace."""

from __future__ import annotations

from pathlib import Path

DEFAULT = Path(__file__).resolve().parents[1].parent / "shared"


def shared_dir(arg: str | None = None) -> Path:
    path = Path(arg) if arg else DEFAULT
    if not (path / "mms-examples").is_dir():
        raise SystemExit(f"{path}: no mms-examples/ folder; give the folder that holds mms-examples/ and "
                         "reference/upstream/ as the first argument (default: ../shared beside the checkout)")
    return path
