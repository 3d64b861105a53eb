"""Read + plan a 10,000-row MMS (all 46 columns, a mix of holds, compounds and inflections).

Goal: < 0.5 s. Prints the figures; run with `.venv/bin/python bench/bench_reader.py [ROWS]`.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from converter.mms import read_mms  # noqa: E402
from converter.mms.columns import (  # noqa: E402
    ALL_COLUMNS,
    INFLECTION_GROUPS,  # noqa: E402
    group_columns,
)
from converter.pipeline import PlanOptions, check  # noqa: E402
from converter.timeline.lexicon import TableLexicon  # noqa: E402
from converter.timeline.planner import plan_mms  # noqa: E402

GLOSSES = ["INDEX", "NICHT", "HAUS", "fa:A", "fa:B", "num:5", "num:1-5-9", "gest:PAUSENPOSITION"]
LEXICON = TableLexicon({"INDEX": 49, "NICHT": 61, "HAUS": 73, "fa:A": 35, "fa:B": 44, "num:1": 39,
                        "num:5": 38, "num:9": 46, "gest:PAUSENPOSITION": 31})


def make_mms(rows: int, seed: int = 0) -> str:
    rng = np.random.default_rng(seed)
    lines = [",".join(ALL_COLUMNS)]
    for i in range(rows):
        gloss = "<HOLD>" if i and rng.random() < 0.1 else GLOSSES[rng.integers(len(GLOSSES))]
        cells = {c: "" for c in ALL_COLUMNS}
        cells["maingloss"] = gloss
        seconds = f"{rng.uniform(0.4, 1.2):.3f}"
        cells["duration"] = f"{rng.integers(60, 140)}%" if rng.random() < 0.5 else seconds
        cells["transition"] = f"{rng.uniform(0.1, 0.5):.3f}"
        cells["framestart"] = cells["frameend"] = "0"
        if rng.random() < 0.1:
            cells["domarm"] = "INDEX"
        for group in INFLECTION_GROUPS:
            if rng.random() < 0.3:
                for c in group_columns(group):
                    cells[c] = "1" if c[-2:] in ("sx", "sy", "sz") else f"{rng.uniform(-0.5, 0.5):.3f}"
        lines.append(",".join(cells[c] for c in ALL_COLUMNS))
    return "\n".join(lines) + "\n"


def main() -> None:
    rows = int(sys.argv[1]) if len(sys.argv) > 1 else 10_000
    text = make_mms(rows)
    runs = []
    cpu = []
    for _ in range(5):
        c0 = time.process_time()
        t0 = time.perf_counter()
        table = read_mms(text)
        t1 = time.perf_counter()
        result = plan_mms(table, LEXICON, PlanOptions())
        t2 = time.perf_counter()
        cpu.append(time.process_time() - c0)
        runs.append((t1 - t0, t2 - t1, t2 - t0))
    assert result.ok, [str(d) for d in result.errors[:5]]
    t0 = time.perf_counter()
    check(text.encode(), LEXICON)
    one_call = time.perf_counter() - t0
    read_s, plan_s, total = (min(r[k] for r in runs) for k in range(3))
    median = float(np.median([r[2] for r in runs]))
    if os.getloadavg()[0] > (os.cpu_count() or 1):
        print(f"note: load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores: wall times inflated")
    print(f"MMS of {rows} rows x {len(ALL_COLUMNS)} columns ({len(text) / 1e6:.1f} MB), "
          f"{len(result.plan.rows)} planned rows, {result.plan.duration:.0f} s of signing")
    print(f"read {read_s * 1000:.0f} ms + plan {plan_s * 1000:.0f} ms = {total * 1000:.0f} ms (best of 5); "
          f"median {median * 1000:.0f} ms; first run {runs[0][2] * 1000:.0f} ms; "
          f"check(bytes) {one_call * 1000:.0f} ms; CPU {min(cpu) * 1000:.0f} ms; goal < 500 ms: "
          f"{'OK' if total < 0.5 else 'MISSED'}")


if __name__ == "__main__":
    main()
