"""`mms-player` command line. Each subcommand group lives in its own module with a `register(sub)`
function that adds its parser and sets `func(args) -> int` (the exit code)."""

from __future__ import annotations

import argparse
import importlib
import sys

# One module per subcommand group; each registers itself.
COMMAND_MODULES: tuple[str, ...] = (
    "check",
    "avatar",
    "serve",
    "render",
    "worker",
    "dictionary",
    "realize",
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="mms-player", description="Realise MultiModal Signstreams (MMS) on a 3D avatar."
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMAND_MODULES:
        importlib.import_module(f"{__name__}.{name}").register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        return 130
    except (OSError, ValueError) as exc:  # user-facing: no stack trace
        print(f"mms-player {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
