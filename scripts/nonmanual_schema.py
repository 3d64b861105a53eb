"""Write the non-manual extension's columns (converter/mms/nonmanual.py) for the editor.

    .venv/bin/python scripts/nonmanual_schema.py [-o web/src/editor/nonmanual-columns.json]

The editor's Inflections tab builds its non-manual controls from this file, so the values and
bounds have one owner (a test keeps the copy equal to the module).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from converter.mms.nonmanual import nonmanual_schema  # noqa: E402

SCHEMA = "nonmanual-columns.json"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", type=Path, default=ROOT / "web" / "src" / "editor" / SCHEMA)
    args = ap.parse_args(argv)
    args.output.write_text(json.dumps(nonmanual_schema(), indent=1) + "\n", encoding="utf-8")
    print(args.output)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
