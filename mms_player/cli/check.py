"""`mms-player check FILE`: read and plan an MMS; print the plan as a table, or the errors."""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import TextIO

from converter.mms.diagnostics import error
from converter.pipeline import check
from converter.timeline.planner import PlanResult, plan_rows_dict

from .options import add_plan_options, plan_options

EXIT_OK = 0
EXIT_INVALID = 2


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("check", help="validate an MMS and show where each row plays",
                       description="Read and plan an MMS file. Exit 0 when valid, 2 when not.")
    p.add_argument("file", metavar="FILE", help="the MMS (.mms.csv; ',' or ';' separated)")
    add_plan_options(p)
    p.add_argument("--fingerspell-unknown", action="store_true",
                   help="spell glosses the dictionary lacks with the finger alphabet (a warning)")
    p.add_argument("--json", action="store_true", help="print the plan and diagnostics as JSON")
    p.set_defaults(func=run, mode="auto")


def _lexicon(path: list[str] | None):
    """(dictionary, None) or (None, error diagnostic) when the folder cannot be read."""
    from converter.dictionary import load_dictionary

    try:
        return load_dictionary(path), None
    except ValueError as exc:  # DictionaryError is a ValueError
        value = ", ".join(path) if path else None
        return None, error("dictionary", str(exc), value=value, hint="give a dictionary folder")


def run(args: argparse.Namespace, out: TextIO | None = None) -> int:
    out = out or sys.stdout
    lexicon, problem = _lexicon(args.dictionary)
    if problem is not None:
        result = PlanResult(None, [problem], [], None)
    else:
        options = plan_options(args, unknown="fingerspell" if args.fingerspell_unknown else "error")
        result = check(Path(args.file), lexicon, options)  # a path, never text
    if args.json:
        json.dump(result.to_dict(), out, indent=1, ensure_ascii=False)
        out.write("\n")
    else:
        print_result(result, out)
    return EXIT_OK if result.ok else EXIT_INVALID


def _fmt(x: object) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    return f"{x:.3f}" if isinstance(x, float) else str(x)


def _nonmanuals(r: dict) -> list[str]:
    """`head=shake`, `headrate=3`; a vector (hiprot) by its name."""
    return [k if isinstance(v, (tuple, list)) else f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}"
            for k, v in r["nonmanuals"].items()]


def print_result(result: PlanResult, out: TextIO) -> None:
    if result.plan is not None:
        head = ("row", "line", "gloss", "class", "start", "end", "speed", "inflections")
        table = [head]
        for r in plan_rows_dict(result.plan):
            gloss = ("  " + str(r["gloss"])) if r["part_of"] is not None else str(r["gloss"])
            if r["arms"]:
                gloss += " [" + ", ".join(f"{a['side']}arm={a['gloss']}" for a in r["arms"]) + "]"
            speed = "hold" if r["hold"] else _fmt(r["speed"])
            table.append((str(r["row"]), str(r["line"]), gloss, _fmt(r["class"]), _fmt(r["start"]),
                          _fmt(r["end"]), speed, ",".join(r["inflections"] + _nonmanuals(r)) or "-"))
        widths = [max(len(row[k]) for row in table) for k in range(len(head))]
        for row in table:
            out.write("  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)).rstrip() + "\n")
    for d in result.warnings + result.errors:
        out.write(str(d) + "\n")
    if result.ok:
        assert result.plan is not None
        n = len({r.row for r in result.plan.rows})
        out.write(f"OK: {n} rows, {result.plan.duration:.3f} s ({result.mode} timing)\n")
    else:
        out.write(f"INVALID: {len(result.errors)} error(s)\n")
