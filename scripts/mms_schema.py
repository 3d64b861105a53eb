"""Write the MMS schema (converter/mms/schema.py) for the web.

    .venv/bin/python scripts/mms_schema.py [-o web/src/generated/mms-schema.json]

The editor and the player read the format's columns, aliases, inflection groups, modes, limits,
cameras and the non-manual extension from this file; a test keeps the committed copy current, and
the server answers the same data at GET /api/schema.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from converter.mms.schema import mms_schema  # noqa: E402

OUTPUT = ROOT / "web" / "src" / "generated" / "mms-schema.json"


def schema_text() -> str:
    return json.dumps(mms_schema(), indent=1) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", type=Path, default=OUTPUT)
    args = ap.parse_args(argv)
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(schema_text(), encoding="utf-8")
    print(args.output)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
