"""How human the arms and hands are, on every upstream example and every project example, on the demo
dictionary and on the reference BVH dictionary (converter/realize/plausibility.py).

    .venv/bin/python bench/bench_arms.py [SHARED_DIR] [--json]

Per case and dictionary, the MMS realised as written ("ours"), measured: frames with an elbow > 3 cm
behind the back plane while its wrist is in front, the deepest hand-hand and hand-body overlap of the
capsules (cm), frames with a joint beyond its range, frames with a swivel jump > 20 deg. The same
measures of the recorded clips the case plays (each clip alone, as recorded) say what the recordings
themselves do. A case passes when every count is 0 where the recorded clips' count is 0, and every
depth is within TOLERANCE or the recorded clips' own depth. Cases whose glosses a dictionary lacks
are skipped.
"""

from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.shared import shared_dir  # noqa: E402
from converter.dictionary import load_dictionary  # noqa: E402
from converter.pipeline import check  # noqa: E402
from converter.realize import realize  # noqa: E402
from converter.realize.plausibility import measure  # noqa: E402
from converter.timeline.planner import PlanOptions  # noqa: E402

TOLERANCE = 0.002  # m: overlaps below this count as contact, not penetration
COUNTS = ("elbow_behind", "joint_limits", "swivel_jumps")
DEPTHS = ("hand_hand", "hand_body")


def example_files(shared: Path) -> list[Path]:
    """Every upstream example and every project example."""
    return sorted((shared / "mms-examples").glob("*.mms.csv")) + sorted((ROOT / "examples").glob("*.mms.csv"))


def dictionaries(shared: Path) -> dict:
    reference = shared / "reference" / "upstream" / "dictionary"
    return {"demo": load_dictionary(), "reference": load_dictionary(reference)}


def clips_report(plan, dictionary) -> dict:
    """The recorded clips a plan plays (maingloss and arm overrides), each measured as recorded:
    counts summed, depths the deepest."""
    glosses = {r.gloss for r in plan.rows if r.gloss is not None}
    glosses |= {a.gloss for r in plan.rows for a in r.arms if a.gloss is not None}
    reports = [measure(dictionary.clip(g)) for g in sorted(glosses, key=str)]
    out = {k: sum(getattr(r, k) for r in reports) for k in COUNTS}
    out.update({k: max((getattr(r, k) for r in reports), default=-1.0) for k in DEPTHS})
    return out


def measure_case(path: Path, dictionary, options: PlanOptions | None = None) -> dict | None:
    """One example on one dictionary: the measures of the realisation ("ours") and of the recorded
    clips it plays ("recorded"); None when the dictionary lacks a gloss of the example."""
    result = check(path, dictionary, options or PlanOptions())
    if not result.ok:
        if all(e.code in ("unknown-gloss", "gloss-unknown") for e in result.errors):
            return None
        raise ValueError(f"{path.name}: {[str(e) for e in result.errors]}")
    return {"ours": measure(realize(result.plan, dictionary).motion),
            "recorded": clips_report(result.plan, dictionary)}


def passes(ours, recorded) -> list[str]:
    """The measures where `ours` fails: above zero (counts) or TOLERANCE (depths) and above the
    recorded clip's own figure."""
    bad = [k for k in COUNTS if getattr(ours, k) > 0 and recorded[k] == 0]
    bad += [k for k in DEPTHS if getattr(ours, k) > max(TOLERANCE, recorded[k] + 1e-6)]
    return bad


def measure_all(shared: Path) -> list[dict]:
    rows = []
    for dname, dictionary in dictionaries(shared).items():
        for path in example_files(shared):
            got = measure_case(path, dictionary)
            if got is None:
                continue
            rows.append({"case": path.name[: -len(".mms.csv")], "dictionary": dname,
                         "ours": got["ours"], "recorded": got["recorded"],
                         "fails": passes(got["ours"], got["recorded"])})
    return rows


def _cm(depth: float) -> str:
    return f"{100 * max(depth, 0.0):4.2f}"


def main() -> None:
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    shared = shared_dir(args[0] if args else None)
    t = time.perf_counter()
    rows = measure_all(shared)
    took = time.perf_counter() - t
    if "--json" in sys.argv:
        print(json.dumps([{"case": r["case"], "dictionary": r["dictionary"], "ours": r["ours"].row(),
                           "recorded": r["recorded"], "fails": r["fails"]} for r in rows], indent=1))
        return
    print(f"{'case':44} {'dict':9} {'elbow>3cm':>11} {'hand-hand cm':>13} {'hand-body cm':>13} "
          f"{'limits':>9} {'swivel':>9}  fails")
    for r in rows:
        o, c = r["ours"].row(), r["recorded"]
        print(f"{r['case']:44} {r['dictionary']:9} {o['elbow_behind']:5d} ({c['elbow_behind']:3d}) "
              f"{o['hand_hand_cm']:6.2f} ({_cm(c['hand_hand'])}) "
              f"{o['hand_body_cm']:6.2f} ({_cm(c['hand_body'])}) "
              f"{o['joint_limits']:4d} ({c['joint_limits']:3d}) "
              f"{o['swivel_jumps']:4d} ({c['swivel_jumps']:3d})  "
              f"{','.join(r['fails'])}")
    print("(in brackets: the recorded clips the case plays, each measured alone)")
    print(f"{sum(1 for r in rows if r['fails'])} of {len(rows)} cases fail; measured in {took:.1f} s; "
          f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")


if __name__ == "__main__":
    main()
