"""Non-manual signals: what they cost and how exactly they do what the MMS asks.

    .venv/bin/python bench/bench_nonmanual.py

- time: realising a 300-row MMS with a non-manual marker on every row (a mix of brows, head shakes,
  gaze at the hands, hip turns and emotions, spans of 1-4 rows) against the same rows without the
  columns (best of 5 after a warm-up; CPU time, the machine is shared);
- head shakes: the rate of the head's yaw by FFT against the asked rate, and its peak against the
  asked amplitude (rates 1.5 to 4 Hz);
- gaze: the largest angle, over every frame of every span, between the eyes' gaze (the eye model of
  converter/nonmanual/eyes.py) and the direction to the hand they follow, dominant and non-dominant,
  mirrored or not;
- hips: the feet's largest drift from their recorded place for hip shifts and turns.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from converter.dictionary import load_dictionary  # noqa: E402
from converter.nonmanual.metrics import feet_drift, gaze_error, head_turn, span_frames, spectrum_peak  # noqa: E402
from converter.pipeline import check  # noqa: E402
from converter.realize import RealizeOptions, realize  # noqa: E402

D = load_dictionary(None)
FPS = 60.0
GLOSSES = ("INDEX", "NICHT", "num:5", "fa:A", "gest:PAUSENPOSITION")
COLUMNS = "brows,head,gaze,hiprotx,hiproty,hiprotz,emotion,emotionintensity"
MARKERS = ("raise,,,,,,,", "furrow,shake,,,,,,", ",,domhand,,,,,", ",,,0,0.25,0,,",
           ",nod,addressee,,,,happy,0.7", ",,ndomhand,,,,sad,1")
HIPS = ("0,0,0,0,0.3,0", "0,0,0,0,-0.5,0", "0,0,0,0.15,0,0", "0,0,0,0,0,0.12", "4,0,0,0,0,0", "0,-6,0,0,0,0",
        "0,0,5,0,0.3,0")


def mms(rows: int, markers: bool, seed: int = 1) -> str:
    rng = np.random.default_rng(seed)
    lines = ["maingloss,duration,transition," + COLUMNS]
    k = 0
    while len(lines) <= rows:
        marker = MARKERS[k % len(MARKERS)] if markers else ",,,,,,,"
        for _ in range(int(rng.integers(1, 5))):  # a span of 1-4 rows
            lines.append(f"{GLOSSES[len(lines) % len(GLOSSES)]},{rng.uniform(0.5, 1.0):.3f},"
                         f"{rng.uniform(0.15, 0.35):.3f},{marker}")
        k += 1
    return "\n".join(lines[: rows + 1]) + "\n"


def realise(text: str, mirror: bool = False):
    r = check(text, D)
    assert r.ok, [str(e) for e in r.errors]
    return realize(r.plan, D, RealizeOptions(fps=FPS, mirror=mirror))


def best_cpu(fn, repeats: int = 5) -> float:
    fn()
    out = []
    for _ in range(repeats):
        c = time.process_time()
        fn()
        out.append(time.process_time() - c)
    return min(out)


def three_rows(columns: str, cell: str) -> str:
    n = columns.count(",") + 1
    rows = [("INDEX", "1.0", "0.5", cell), ("NICHT", "1.0", "0.2", cell), ("INDEX", "1.0", "0.2", cell),
            ("gest:PAUSENPOSITION", "0.5", "0.3", ",".join([""] * n))]
    return f"maingloss,duration,transition,{columns}\n" + "\n".join(",".join(r) for r in rows) + "\n"


def main() -> int:
    plans = {m: check(mms(300, m), D).plan for m in (False, True)}
    t0 = best_cpu(lambda: realize(plans[False], D))
    t1 = best_cpu(lambda: realize(plans[True], D))
    frames = realize(plans[True], D).motion.frames
    spans = len(realize(plans[True], D).nonmanuals)
    print(f"realise 300 rows ({frames} frames): {t0 * 1000:.0f} ms without, {t1 * 1000:.0f} ms with "
          f"{spans} non-manual spans (x{t1 / t0:.2f}), CPU time")

    plain = realise(three_rows("head", "")).motion
    worst_rate = worst_amp = 0.0
    for rate, amp in ((1.5, 0.15), (2.5, 0.2), (3.0, 0.2), (4.0, 0.3)):
        res = realise(three_rows("head,headrate,headamplitude", f"shake,{rate},{amp}"))
        k = span_frames(res.nonmanuals[0], res.motion)
        yaw = head_turn(res.motion, plain)[k, 1]
        worst_rate = max(worst_rate, abs(spectrum_peak(yaw, FPS) - rate) / rate)
        worst_amp = max(worst_amp, abs(np.abs(yaw).max() - amp) / amp)
    print(f"head shake: rate error (FFT of the head's yaw) <= {worst_rate * 100:.2f} %, "
          f"amplitude error <= {worst_amp * 100:.2f} % (1.5-4 Hz, 0.15-0.3 rad)")

    errors = []
    for target in ("domhand", "ndomhand"):
        for mirror in (False, True):
            res = realise(three_rows("gaze", target), mirror)
            errors.append(gaze_error(res.motion, res.nonmanuals[0], mirror))
    role = realise((ROOT / "examples" / "role-shift.mms.csv").read_text(encoding="utf-8"))
    errors.append(gaze_error(role.motion, next(s for s in role.nonmanuals if s.value == ("domhand",))))
    every = np.concatenate(errors)
    print(f"gaze at a hand: max {every.max():.4f} deg, median {np.median(every):.2e} deg over {len(every)} "
          "frames (dom/ndom, mirrored or not, and the role-shift example)")

    cols = "hiprelocx,hiprelocy,hiprelocz,hiprotx,hiproty,hiprotz"
    plain = realise(three_rows(cols, ",,,,,")).motion
    drift = max(feet_drift(realise(three_rows(cols, v)).motion, plain) for v in HIPS)
    print(f"hips: feet drift max {drift * 1000:.3f} mm (shifts up to 6 cm, turns up to 0.5 rad)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
