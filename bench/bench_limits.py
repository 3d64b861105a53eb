"""What the engine's limits cost and save: the hostile inputs of the hardening issue, timed through
`check` / `realize`, and the memory of a realisation per frame-joint (realise, then each writer).

    .venv/bin/python bench/bench_limits.py [SECONDS]   (the motion measured: 300 s by default)

Figures in docs/performance.md ("Limits and hostile input").
"""

from __future__ import annotations

import sys
import time
import tracemalloc
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from converter.dictionary import load_dictionary  # noqa: E402
from converter.limits import LimitExceeded  # noqa: E402
from converter.pipeline import check  # noqa: E402
from converter.realize import RealizeOptions, realize  # noqa: E402
from converter.writers import FORMATS, write_motion  # noqa: E402

EXAMPLE = (ROOT / "examples" / "relative-timing.mms.csv").read_bytes()
HOSTILE = {
    "tiny duration (1e-17 s)": b"maingloss,duration\nINDEX,1e-17\n",
    "CR-only, 494,995 unknown rows (990 kB)": b"maingloss\r" + b"A\r" * 494_995,
    "CR-only, 150,000 unknown rows (300 kB, under the reader's row limit)": b"maingloss\r" + b"A\r" * 150_000,
    "900,000 commas on the last line (900 kB)": EXAMPLE.rstrip(b"\n") + b"," * 900_000 + b"\n",
    "10^5-column header (789 kB)": b",".join(b"c%d" % j for j in range(100_000)) + b"\nINDEX\n",
}


def _timed(fn):
    """(result, seconds, peak traced bytes): timed once as is, then once more under tracemalloc (which
    slows allocation-heavy code several times, so it is not timed)."""
    def call():
        try:
            return fn()
        except LimitExceeded as exc:
            return exc

    t0 = time.perf_counter()
    out = call()
    dt = time.perf_counter() - t0
    tracemalloc.start()
    call()
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return out, dt, peak


def main() -> None:
    d = load_dictionary(None)
    print("hostile input through check (read + plan):")
    for name, data in HOSTILE.items():
        result, dt, peak = _timed(lambda data=data: check(data, d))
        codes = sorted({e.code for e in result.errors})
        body = len(str(result.to_dict()))
        print(f"  {name}: {dt * 1000:.0f} ms, peak {peak / 1e6:.1f} MB traced, {len(result.errors)} errors "
              f"({', '.join(codes)}), result {body / 1e3:.0f} kB")
    day = check(b"maingloss,framestart,frameend\nINDEX,0,1\nINDEX,86000,86001\n", d).plan
    out, dt, peak = _timed(lambda: realize(day, d, RealizeOptions(fps=60, max_frame_joints=4_000_000)))
    print(f"  24-hour plan, realize(max_frame_joints=4e6): {type(out).__name__} in {dt * 1000:.1f} ms, "
          f"peak {peak / 1e6:.2f} MB traced")

    secs, fps = float(sys.argv[1]) if len(sys.argv) > 1 else 300.0, 60.0
    plan = check(f"maingloss,framestart,frameend\nINDEX,0,1\nINDEX,{secs - 1:g},{secs:g}\n".encode(), d).plan
    motion, dt, peak = _timed(lambda: realize(plan, d, RealizeOptions(fps=fps)).motion)
    size = motion.frames * motion.skeleton.joint_count
    print(f"memory per frame-joint ({secs:g} s at {fps:g} fps = {motion.frames} frames x "
          f"{motion.skeleton.joint_count} joints = {size:,}):")
    print(f"  realize: {dt:.2f} s, peak {peak / size:.0f} bytes per frame-joint")
    for fmt in FORMATS:
        body, dt, peak = _timed(lambda fmt=fmt: write_motion(motion, fmt))
        print(f"  write {fmt}: {dt:.2f} s, peak {peak / size:.0f} bytes per frame-joint, "
              f"output {len(body) / size:.0f} bytes per frame-joint")


if __name__ == "__main__":
    main()
