"""One summary of a list of timings for every benchmark that prints them: median and 95th percentile
(the nearest-rank value), optionally the best."""

from __future__ import annotations

import statistics


def summary(ms: list[float], digits: int = 0, best: bool = False) -> str:
    xs = sorted(ms)
    p95 = xs[min(len(xs) - 1, int(0.95 * len(xs)))]
    text = f"median {statistics.median(xs):.{digits}f} ms, p95 {p95:.{digits}f} ms"
    return text + (f", best {xs[0]:.{digits}f} ms" if best else "")
