"""HamNoSys vocabulary: coverage, unsupported symbols, agreement with SignWriting, plausibility, build time.

    .venv/bin/python bench/bench_hamnosys.py [--wheel signwriting-0.1.19-py3-none-any.whl]

Reads the 1,364 glossed entries of the signwriting wheel's parallel.json, parses and synthesises each
(as `mms-player dictionary build-hamnosys` does), writes the folder to a temporary directory and
prints the figures of docs/hamnosys.md.
"""

from __future__ import annotations

import argparse
import collections
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from converter.hamnosys.signwriting import (
    first_hand,  # noqa: E402
    palm_seen,  # noqa: E402
)
from converter.hamnosys.synth.handshapes import handshape_class, sw_group  # noqa: E402
from converter.hamnosys.vocabulary import (  # noqa: E402
    read_parallel,
    signwriting_wheel,
    synthesise_all,
    write_vocabulary,
)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--wheel", type=Path, default=None)
    args = ap.parse_args()
    wheel = args.wheel or signwriting_wheel()
    t0 = time.perf_counter()
    entries = read_parallel(wheel)
    results = synthesise_all(entries)
    t1 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        write_vocabulary(Path(tmp) / "hamnosys", results)
        size = sum(f.stat().st_size for f in (Path(tmp) / "hamnosys").rglob("*") if f.is_file())
    t2 = time.perf_counter()
    n = len(results)
    parsed = sum(r.parsed for r in results)
    ok = [r for r in results if r.ok]
    print(f"entries with German glosses: {n}")
    print(f"parse completely:  {parsed} ({parsed / n:.1%})")
    print(f"synthesise (and pass every check): {len(ok)} ({len(ok) / n:.1%})")
    print(f"build: synthesise + check {t1 - t0:.1f} s, write {t2 - t1:.1f} s, total {t2 - t0:.1f} s; "
          f"folder {size / 1e6:.1f} MB")

    symbols: collections.Counter[str] = collections.Counter()
    entries_with: collections.Counter[str] = collections.Counter()
    for r in results:
        if r.description is None:
            continue
        seen = set()
        for p in r.description.problems:
            symbols[p.symbol] += 1
            seen.add(p.symbol)
        for s in seen:
            entries_with[s] += 1
    print("\nunsupported symbols (occurrences, entries), in the transcription used:")
    for s, c in symbols.most_common():
        print(f"  {s:28s} {c:4d} {entries_with[s]:4d}")
    errors = sum(1 for r in results if r.description is None)
    print(f"  malformed transcriptions (no readable one): {errors}")
    why: collections.Counter[str] = collections.Counter()
    for r in results:
        if r.parsed and not r.ok:
            text = r.unsupported or r.check_problems[0]
            why[" ".join(w for w in text.split() if not any(ch.isdigit() for ch in w))[:70]] += 1
    print("\nparsed but not synthesised:")
    for k, c in why.most_common():
        print(f"  {c:4d}  {k}")

    def agreement(pick):
        hs = pa = m = 0
        for r in ok:
            sw = pick(r.entry.signwriting)
            if sw is None or r.start is None:
                continue
            m += 1
            hs += handshape_class(r.start.shape) == sw_group(sw.base)
            pa += palm_seen(r.start.palm) == sw.palm_seen
        return m, hs / m, pa / m

    def first_right(fsw: str):
        from converter.hamnosys.signwriting import _SYMBOL, HandSymbol

        for mt in _SYMBOL.finditer(fsw or ""):
            base, rot = int(mt.group(1), 16), int(mt.group(3), 16)
            if 0x100 <= base <= 0x204 and rot < 8:
                return HandSymbol(base, int(mt.group(2)), rot)
        return first_hand(fsw)

    m, hs, pa = agreement(first_hand)
    print(f"\nagreement with the SignWriting transcription ({m} synthesised entries with a hand symbol):")
    print(f"  first hand symbol:        handshape class {hs:.1%}, palm facing {pa:.1%}")
    m, hs, pa = agreement(first_right)
    print(f"  first right-hand symbol:  handshape class {hs:.1%}, palm facing {pa:.1%}")
    worst_categories(ok)
    print(f"\nplausibility: {len(ok)} clips pass every check (the build keeps no other); "
          f"{sum(1 for r in results if r.check_problems)} synthesised entries were refused by a check")


def worst_categories(ok, top: int = 8) -> None:
    """Where the synthesis and the first hand symbol disagree most (by the notated handshape and by
    the notated orientation), and the best any mapping from those notated categories alone could do:
    one answer per category, the one the SignWriting transcriptions give most often (an upper bound
    for a synthesis whose start handshape or palm depends on the notated category only)."""
    rows = [(r, first_hand(r.entry.signwriting)) for r in ok if r.start is not None]
    rows = [(r, sw) for r, sw in rows if sw is not None]

    def table(title, key, ours, theirs):
        seen: dict[str, collections.Counter] = collections.defaultdict(collections.Counter)
        miss: collections.Counter[str] = collections.Counter()
        for r, sw in rows:
            k = key(r)
            seen[k][theirs(sw)] += 1
            miss[k] += ours(r) != theirs(sw)
        bound = sum(max(c.values()) for c in seen.values()) / len(rows)
        print(f"\n{title}: most disagreements (the notation's category: misses of entries, "
              f"SignWriting's answers); best one answer per category could reach {bound:.1%}")
        for k, c in miss.most_common(top):
            answers = ", ".join(f"{a} {n}" for a, n in seen[k].most_common(3))
            print(f"  {k:44s} {c:3d} of {sum(seen[k].values()):3d}   ({answers})")

    table("handshape", lambda r: r.description.dominant.handshape.describe(),
          lambda r: handshape_class(r.start.shape), lambda sw: sw_group(sw.base))

    def orientation(r):
        o = r.description.dominant.orientation
        f = o.extfinger + (f"/{o.extfinger_between}" if o.extfinger_between else "")
        return f"fingers {f}, palm {o.palm}" + (f"/{o.palm_between}" if o.palm_between else "")

    table("palm facing", orientation, lambda r: palm_seen(r.start.palm), lambda sw: sw.palm_seen)


if __name__ == "__main__":
    main()
