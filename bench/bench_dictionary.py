"""How fast the demo dictionary loads: the index (budget 0.5 s), each clip, the whole set; build time.

    .venv/bin/python bench/bench_dictionary.py
"""

from __future__ import annotations

import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from converter.dictionary import load_dictionary  # noqa: E402
from converter.dictionary.demo import build_demo  # noqa: E402
from converter.dictionary.load import DEMO_DICTIONARY  # noqa: E402

INDEX_BUDGET_S = 0.5


def _timed(fn, repeat: int) -> list[float]:
    out = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t)
    return out


def main() -> int:
    index = _timed(load_dictionary, 20)
    d = load_dictionary()
    glosses = d.glosses()

    def all_clips() -> None:
        fresh = load_dictionary()
        for g in glosses:
            fresh.clip(g)

    whole = _timed(all_clips, 5)
    per_clip = [t / len(glosses) for t in whole]
    size = sum(f.stat().st_size for f in DEMO_DICTIONARY.rglob("*") if f.is_file())
    with tempfile.TemporaryDirectory() as tmp:
        build = _timed(lambda: build_demo(Path(tmp) / "demo"), 1)
    print(f"demo dictionary: {len(glosses)} glosses, {size / 1e3:.0f} kB on disk")
    print(f"load index:      median {statistics.median(index) * 1e3:.1f} ms, max {max(index) * 1e3:.1f} ms "
          f"(budget {INDEX_BUDGET_S * 1e3:.0f} ms)")
    print(f"index + clips:   median {statistics.median(whole) * 1e3:.0f} ms for all {len(glosses)} clips "
          f"({statistics.median(per_clip) * 1e3:.2f} ms per clip)")
    print(f"build-demo:      {build[0]:.2f} s (compile, check and write every clip)")
    return 0 if max(index) < INDEX_BUDGET_S else 1


if __name__ == "__main__":
    raise SystemExit(main())
