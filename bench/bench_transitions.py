"""Jump in angular velocity at the joins between rows: ours vs upstream's, on the shared reference cases.

Both realise the same MMS on the same dictionary (reference/upstream/dictionary of the shared folder:
the first argument, else ../shared beside the checkout; bench/shared.py); the upstream motion is its
own BVH export (cases/<case>.bvh). At every join (a clip's last frame before
a transition, and the next clip's first frame) the change of angular velocity, norm over all joints,
is measured frame to frame. Upstream eases each Euler channel to zero velocity, so its jumps are the
clips' own end velocities; ours keep the velocity.

    .venv/bin/python bench/bench_transitions.py [SHARED_DIR]
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.shared import shared_dir  # noqa: E402
from converter.bvh import read_bvh  # noqa: E402
from converter.dictionary import load_dictionary  # noqa: E402
from converter.pipeline import check  # noqa: E402
from converter.realize import realize, row_frames  # noqa: E402
from converter.realize.smoothness import join_frames, velocity_jumps  # noqa: E402
from converter.timeline.planner import PlanOptions  # noqa: E402

GOAL = 0.25  # ours at most this fraction of upstream's mean jump, in every case


def cases(shared: Path) -> list[str]:
    """Names of the shared reference cases (cases/<name>.mms.csv)."""
    folder = shared / "reference" / "upstream" / "cases"
    return sorted(c.name[: -len(".mms.csv")] for c in folder.glob("*.mms.csv"))


def measure_case(shared: Path, name: str, dictionary=None) -> dict:
    """One case: number of joins, our and upstream's mean jump (rad/s) and their ratio."""
    ref = shared / "reference" / "upstream"
    dictionary = dictionary or load_dictionary(ref / "dictionary")
    timeline = json.loads((ref / "cases" / f"{name}.timeline.json").read_text())
    mode = "absolute" if "--use-relative-time" not in timeline.get("flags", []) else "relative"
    result = check(ref / "cases" / f"{name}.mms.csv", dictionary, PlanOptions(mode=mode))
    motion = realize(result.plan, dictionary).motion
    ours = velocity_jumps(motion.rotations, motion.fps,
                          join_frames([row_frames(r, motion.fps) for r in result.plan.rows]))
    up = read_bvh(ref / "cases" / f"{name}.bvh").motion
    first = int(timeline["action_frame_range"][0])
    spans = [(int(r["start_frame"]) - first, int(r["end_frame"]) - first) for r in timeline["rows"]]
    theirs = velocity_jumps(up.rotations, up.fps, join_frames(spans))
    row = {"case": name, "joins": len(ours), "ours": float(np.mean(ours)) if len(ours) else 0.0,
           "upstream": float(np.mean(theirs)) if len(theirs) else 0.0}
    row["ratio"] = row["ours"] / row["upstream"] if row["upstream"] else float("nan")
    return row


def measure(shared: Path) -> list[dict]:
    dictionary = load_dictionary(shared / "reference" / "upstream" / "dictionary")
    return [measure_case(shared, name, dictionary) for name in cases(shared)]


def main() -> None:
    shared = shared_dir(sys.argv[1] if len(sys.argv) > 1 else None)
    rows = measure(shared)
    print(f"{'case':32} {'joins':>5} {'ours rad/s':>11} {'upstream':>9} {'ratio':>6}")
    for r in rows:
        print(f"{r['case']:32} {r['joins']:5d} {r['ours']:11.3f} {r['upstream']:9.3f} {r['ratio']:6.3f}")
    ours = sum(r["ours"] * r["joins"] for r in rows) / max(sum(r["joins"] for r in rows), 1)
    theirs = sum(r["upstream"] * r["joins"] for r in rows) / max(sum(r["joins"] for r in rows), 1)
    print(f"{'all joins (mean)':32} {'':5} {ours:11.3f} {theirs:9.3f} {ours / theirs:6.3f}")


if __name__ == "__main__":
    main()
