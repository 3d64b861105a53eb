"""Fuzz campaign over the public entry points: `check` (read + plan), `realize`, every writer, and the
HTTP routes through Flask's test client.

A grammar writes MMS files the way people and programs get them wrong: known and unknown columns and
glosses, compounds, holds, numbers at and beyond every bound (1e-17, 5e-324, nan, 1e400, decimal
commas, percentages), three separators, CR / LF / CRLF, quotes, BOM and other encodings, extra
cells, then byte-level mutations. Every case must end in a result or an expected error (diagnostics;
`LimitExceeded`; an HTTP 4xx with a JSON body): anything else is an unexpected exception.

    .venv/bin/python bench/bench_fuzz.py [--cases 100000] [--seed 1] [--workers 2]

prints cases, unexpected exceptions (must be 0), calls over 5 s (must be 0) and the peak memory
(ru_maxrss, must stay under --max-rss-mb). tests/test_fuzz.py runs the same campaign at a small budget
and through hypothesis.
"""

from __future__ import annotations

import argparse
import math
import random
import resource
import sys
import time
import traceback
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Protocol, TypeVar

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from converter.limits import LimitExceeded  # noqa: E402
from converter.mms.columns import ALL_COLUMNS, INFLECTION_GROUPS  # noqa: E402
from converter.mms.nonmanual import BY_NAME, NONMANUAL_COLUMNS, Choice  # noqa: E402
from converter.pipeline import check  # noqa: E402
from converter.realize import RealizeOptions, realize  # noqa: E402
from converter.timeline.planner import PlanOptions  # noqa: E402
from converter.writers import FORMATS, write_motion  # noqa: E402

T = TypeVar("T")
SLOW_SECONDS = 5.0
MAX_FRAME_JOINTS = 30_000  # per realisation: keeps a case cheap; a bigger plan must raise LimitExceeded
FPS = (1.0, 5.0, 12.0, 24.0, 30.0, 60.0)
# Realising costs some 50x planning: one valid plan in REALIZE_EVERY is realised and written (each
# writer in turn), one case in HTTP_EVERY also goes through an HTTP route (tests set both to 1).
REALIZE_EVERY = 25
HTTP_EVERY = 50


class Chooser(Protocol):
    """Where the grammar's choices come from: a seeded random.Random, or hypothesis (tests)."""

    def integer(self, lo: int, hi: int) -> int: ...


class RandomChooser:
    def __init__(self, rng: random.Random) -> None:
        self.rng = rng

    def integer(self, lo: int, hi: int) -> int:
        return self.rng.randint(lo, hi)


def pick(c: Chooser, items: Sequence[T]) -> T:
    return items[c.integer(0, len(items) - 1)]


def chance(c: Chooser, percent: int) -> bool:
    return c.integer(0, 99) < percent


# -- the grammar ---------------------------------------------------------------------------------

NUMBERS = ("0", "0.5", "1", "-1", "0,5", "1.5", "60", "61", "86400", "86401", "1e-17", "5e-324", "1e-3",
           "0.0009", "1e400", "nan", "inf", "-inf", "1.000,5", "abc", " 0.3 ", "80%", "%", "1%", "1000%",
           "0.5%", "1e3%", "6.2832", "-6.3", "100", "-100", "0.001", "0x10", "1_0", "２", "", "")
JUNK = ("", " ", "<HOLD>", "<hold>", "x", "INDX", "fa:", "num:", "num:1-", "num:-", "-", "fa:A-B-C", "é",
        "\u202e", "a\"b", "😀", "A" * 300, "num:1-5-3-9-2", "fa:Z-Z-Z-Z-Z-Z-Z-Z")
JUNK_COLUMNS = ("", "q", "mainglos", "Duration ", "DOMARM", "domgloss", "ndomgloss", "frame start", "x" * 90,
                "maingloss", "extra", "é")


@dataclass(frozen=True)
class Vocabulary:
    glosses: tuple[str, ...]  # the dictionary's


def _number(c: Chooser) -> str:
    if chance(c, 60):
        return pick(c, NUMBERS)
    exp = c.integer(-8, 6)
    value = c.integer(-1000, 1000) / 100 * 10.0 ** exp
    return f"{value:.{c.integer(0, 6)}g}"


def _gloss(c: Chooser, vocab: Vocabulary) -> str:
    roll = c.integer(0, 99)
    if roll < 55:
        return pick(c, vocab.glosses)
    if roll < 70:  # a compound of known parts (or not)
        cls = pick(c, ("num", "fa", "gest", ""))
        parts = [pick(c, vocab.glosses).split(":")[-1] for _ in range(c.integer(1, 5))]
        return (f"{cls}:" if cls else "") + "-".join(parts)
    if roll < 80:
        return "<HOLD>"
    return pick(c, JUNK)


def _sane_cell(c: Chooser, column: str, row: int, vocab: Vocabulary) -> str:
    """A value a careful author writes: known glosses, timings in range, values inside the bounds."""
    if column == "maingloss":
        return pick(c, vocab.glosses) if chance(c, 85) else "num:" + "-".join(
            str(c.integer(1, 9)) for _ in range(c.integer(2, 5)))
    if column in ("domarm", "ndomarm"):
        return "" if chance(c, 70) else pick(c, vocab.glosses) if row or chance(c, 50) else ""
    if column == "duration":
        return f"{c.integer(20, 150)}%" if chance(c, 40) else f"{c.integer(1, 3000) / 1000:g}"
    if column == "transition":
        return f"{c.integer(0, 800) / 1000:g}"
    if column in ("framestart", "frameend"):
        start = row * 1.5 + c.integer(0, 400) / 1000
        return f"{start:g}" if column == "framestart" else f"{start + c.integer(1, 1000) / 1000:g}"
    spec = BY_NAME.get(column)
    if isinstance(spec, Choice):
        return pick(c, spec.values)
    if spec is not None and hasattr(spec, "lo"):
        return f"{spec.lo + (spec.hi - spec.lo) * c.integer(0, 100) / 100:.3g}"
    return f"{c.integer(-30, 30) / 100:g}"  # inside every inflection bound


def _cell(c: Chooser, column: str, row: int, vocab: Vocabulary, sane: bool) -> str:
    if sane and chance(c, 97):
        return _sane_cell(c, column, row, vocab)
    if chance(c, 15):
        return ""
    if column in ("maingloss", "domarm", "ndomarm", "domgloss", "ndomgloss"):
        return _gloss(c, vocab)
    spec = BY_NAME.get(column)
    if isinstance(spec, Choice) and chance(c, 80):
        return pick(c, spec.values + ("nope", spec.values[0].upper()))
    return _number(c)


def _sane_header(c: Chooser) -> list[str]:
    names = ["maingloss"] + list(pick(c, ((), ("duration",), ("duration", "transition"),
                                          ("framestart", "frameend"))))
    if chance(c, 30):
        names.append(pick(c, ("domarm", "ndomarm")))
    for _ in range(c.integer(0, 2)):
        if chance(c, 60):
            group = pick(c, tuple(INFLECTION_GROUPS))
            names += [group + suffix for suffix in INFLECTION_GROUPS[group]]
        else:
            names.append(pick(c, tuple(s.name for s in BY_NAME.values() if isinstance(s, Choice))))
    return list(dict.fromkeys(names))  # no duplicates


def _header(c: Chooser, sane: bool) -> list[str]:
    if sane:
        return _sane_header(c)
    known = ALL_COLUMNS + NONMANUAL_COLUMNS
    names = ["maingloss"] if chance(c, 90) else []
    timing = pick(c, ((), ("duration",), ("duration", "transition"), ("framestart", "frameend"),
                      ("framestart", "frameend", "duration", "transition")))
    names += list(timing)
    if chance(c, 30):
        names += ["domarm"] if chance(c, 50) else ["ndomarm"]
    if chance(c, 40):  # a whole inflection / non-manual group, or a few loose columns
        group = pick(c, known[4:])
        stem = group[:-1] if group[-1] in "xyz" else group
        names += [n for n in known if n.startswith(stem)][:6]
    for _ in range(c.integer(0, 2)):
        names.append(pick(c, known) if chance(c, 60) else pick(c, JUNK_COLUMNS))
    if chance(c, 20):
        k = c.integer(0, len(names))
        names.insert(k, names.pop(0)) if names else None
    return names or ["maingloss"]


def _quote(c: Chooser, cell: str, sep: str) -> str:
    if sep in cell or '"' in cell or "\n" in cell or chance(c, 5):
        return '"' + cell.replace('"', '""') + '"'
    return cell


def mms_text(c: Chooser, vocab: Vocabulary) -> str:
    sep = pick(c, (",", ",", ",", ";", "\t"))
    end = pick(c, ("\n", "\n", "\r\n", "\r"))
    sane = chance(c, 60)  # mostly valid (reaches realize and the writers), else anything goes
    header = _header(c, sane)
    lines = [sep.join(_quote(c, h, sep) for h in header)]
    for row in range(pick(c, (0, 1, 1, 2, 3, 4, 6, 10, 30)) or int(sane)):
        cells = [_cell(c, h.strip().lower(), row, vocab, sane) for h in header]
        if chance(c, 5):
            cells += [_cell(c, "duration", row, vocab, sane)] * c.integer(1, 3)  # extra cells
        if chance(c, 5) and cells:
            cells = cells[: c.integer(0, len(cells) - 1)]  # missing cells
        lines.append(sep.join(_quote(c, x, sep) for x in cells))
        if chance(c, 4):
            lines.append(pick(c, ("", sep * len(header), "  ")))  # blank-ish lines
    if chance(c, 5):
        lines.insert(0, "")
    if chance(c, 2):  # pathological shapes: a very wide line, a flood of rows, a wide header
        lines.append(pick(c, (sep * 1500, end.join(["A"] * 400), sep.join(["x"] * 1200))))
    text = end.join(lines) + (end if chance(c, 70) else "")
    if chance(c, 3):
        text = "\ufeff" + text
    return text


MUTATION_BYTES = b',;\t"\r\n\x00%:-<>.\xff\xc3'


def mutate(c: Chooser, data: bytes) -> bytes:
    """A few byte-level edits: drop, insert, duplicate a span, truncate."""
    out = bytearray(data)
    for _ in range(c.integer(1, 4)):
        op = c.integer(0, 3)
        at = c.integer(0, len(out)) if out else 0
        if op == 0 and out:
            del out[at : at + c.integer(1, 8)]
        elif op == 1:
            out[at:at] = bytes([pick(c, MUTATION_BYTES)]) * c.integer(1, 3)
        elif op == 2 and out:
            span = out[at : at + c.integer(1, 40)]
            out[at:at] = span * c.integer(1, 4)
        else:
            out = out[:at]
    return bytes(out)


def mms_bytes(c: Chooser, vocab: Vocabulary) -> bytes:
    text = mms_text(c, vocab)
    encoding = pick(c, ("utf-8",) * 8 + ("cp1252", "utf-16"))
    data = text.encode(encoding, errors="replace")
    return mutate(c, data) if chance(c, 10) else data


# -- the entry points ----------------------------------------------------------------------------

@dataclass
class Tally:
    cases: int = 0
    calls: Counter = field(default_factory=Counter)  # entry point -> calls
    expected: Counter = field(default_factory=Counter)  # outcome -> count (valid, invalid, limit, 4xx)
    unexpected: list[str] = field(default_factory=list)  # "entry: error" with the input
    slow: list[str] = field(default_factory=list)
    slowest: float = 0.0

    def timed(self, name: str, data: bytes, fn: Callable[[], T]) -> T:
        self.calls[name] += 1
        t0 = time.perf_counter()
        try:
            return fn()
        finally:
            dt = time.perf_counter() - t0
            self.slowest = max(self.slowest, dt)
            if dt > SLOW_SECONDS:
                self.slow.append(f"{name} took {dt:.1f} s on {data[:200]!r}")


@dataclass
class Campaign:
    """The engine loaded once, and (optionally) the HTTP app's test client."""

    dictionary: object
    client: object | None = None
    tally: Tally = field(default_factory=Tally)
    realize_every: int = REALIZE_EVERY
    http_every: int = HTTP_EVERY

    @cached_property
    def vocabulary(self) -> Vocabulary:
        return Vocabulary(tuple(sorted(str(g) for g in self.dictionary.glosses())))

    def run(self, c: Chooser, data: bytes) -> None:
        t = self.tally
        t.cases += 1
        try:
            self._engine(c, data)
        except Exception as exc:  # noqa: BLE001 - counted and reported: the point of the campaign
            t.unexpected.append(f"{exc.__class__.__name__}: {exc} on {data[:300]!r}\n"
                                + "".join(traceback.format_exc(limit=-3)))
        if self.client is not None and t.cases % self.http_every == 0:
            try:
                self._http(c, data)
            except Exception as exc:  # noqa: BLE001
                t.unexpected.append(f"http {exc.__class__.__name__}: {exc} on {data[:300]!r}")

    def _engine(self, c: Chooser, data: bytes) -> None:
        t = self.tally
        options = PlanOptions(mode=pick(c, ("auto",) * 6 + ("relative", "absolute")),
                              without_inflection=chance(c, 10), ignore_gloss_duration=chance(c, 10),
                              unknown="fingerspell" if chance(c, 10) else "error")
        result = t.timed("check", data, lambda: check(data, self.dictionary, options))
        result.to_dict()  # the `check --json` shape must build
        if not result.ok:
            assert result.errors, "an invalid result without errors"
            t.expected["invalid"] += 1
            return
        t.expected["valid"] += 1
        if t.expected["valid"] % self.realize_every:
            return
        fps = pick(c, FPS)
        opts = RealizeOptions(fps=fps, mirror=chance(c, 20), max_frame_joints=MAX_FRAME_JOINTS)
        try:
            realised = t.timed("realize", data, lambda: realize(result.plan, self.dictionary, opts))
        except LimitExceeded:
            t.expected["limit"] += 1
            return
        motion = realised.motion
        assert motion.frames >= 1 and all(math.isfinite(x) for x in motion.rotations.ravel()[:64])
        fmt = FORMATS[t.calls["realize"] % len(FORMATS)]
        body = t.timed(f"write {fmt}", data, lambda: write_motion(motion, fmt))
        assert len(body) > 0
        t.expected["realised"] += 1

    def _http(self, c: Chooser, data: bytes) -> None:
        t = self.tally
        route = pick(c, ("/api/check", "/api/realize?format=glb", "/api/realize?format=json",
                         "/api/realize?format=bvh&fps=12", "/api/realize?format=paths",
                         "/api/mms/animation?fps=10"))
        multipart = chance(c, 30)

        def post():
            if multipart:
                import io

                return self.client.post(route, data={"file": (io.BytesIO(data), "f.mms.csv")},
                                        content_type="multipart/form-data")
            return self.client.post(route, data=data, content_type="text/csv")

        resp = t.timed(f"http {route.split('?')[0]}", data, post)
        if resp.status_code >= 500:
            raise AssertionError(f"{route} answered {resp.status_code}: {resp.get_data()[:300]!r}")
        if resp.status_code >= 400:
            body = resp.get_json(silent=True)
            if not isinstance(body, dict) or "errors" not in body:
                raise AssertionError(f"{route} answered {resp.status_code} without a JSON error body")
            t.expected[f"http {resp.status_code}"] += 1
        else:
            t.expected["http 200"] += 1


def make_campaign(http: bool = True, work_dir: str | None = None) -> Campaign:
    from converter.dictionary import load_dictionary

    client = None
    if http:
        import tempfile

        from server.app import create_app

        # Small request limits keep a case cheap: a 10-minute animation legitimately takes many seconds,
        # and the 5 s budget is per call (the limits bound the work; they are what is fuzzed).
        app = create_app({"work_dir": work_dir or tempfile.mkdtemp(prefix="mms-fuzz-"), "max_rows": 200,
                          "max_duration": 30.0})
        client = app.test_client()
    return Campaign(load_dictionary(None), client)


def run_random(campaign: Campaign, cases: int, seed: int, progress: bool = False) -> Tally:
    rng = random.Random(seed)
    c = RandomChooser(rng)
    vocab = campaign.vocabulary
    t0 = time.perf_counter()
    for k in range(cases):
        campaign.run(c, mms_bytes(c, vocab))
        if progress and (k + 1) % 10_000 == 0:
            print(f"  {k + 1} cases, {time.perf_counter() - t0:.0f} s, "
                  f"{len(campaign.tally.unexpected)} unexpected", flush=True)
    return campaign.tally


def peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def _worker(job: tuple[int, int, bool, int]) -> dict:
    """One process's share: its own campaign (engine, app) on its own seed; a plain summary back."""
    cases, seed, http, index = job
    campaign = make_campaign(http=http)
    base = peak_rss_mb()
    tally = run_random(campaign, cases, seed, progress=index == 0)
    return {"cases": tally.cases, "calls": tally.calls, "expected": tally.expected,
            "unexpected": tally.unexpected, "slow": tally.slow, "slowest": tally.slowest,
            "base": base, "peak": peak_rss_mb()}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cases", type=int, default=100_000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--workers", type=int, default=2, help="processes (seeds seed, seed + 1, ...)")
    ap.add_argument("--max-rss-mb", type=float, default=600.0,
                    help="the stated peak-memory bound, per process")
    ap.add_argument("--no-http", action="store_true")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    share = [args.cases // args.workers + (k < args.cases % args.workers) for k in range(args.workers)]
    jobs = [(n, args.seed + k, not args.no_http, k) for k, n in enumerate(share)]
    if args.workers == 1:
        parts = [_worker(jobs[0])]
    else:
        import multiprocessing

        with multiprocessing.get_context("spawn").Pool(args.workers) as pool:
            parts = pool.map(_worker, jobs)
    elapsed = time.perf_counter() - t0
    cases = sum(p["cases"] for p in parts)
    calls: Counter = sum((p["calls"] for p in parts), Counter())
    expected: Counter = sum((p["expected"] for p in parts), Counter())
    unexpected = [u for p in parts for u in p["unexpected"]]
    slow = [x for p in parts for x in p["slow"]]
    peak = max(p["peak"] for p in parts)
    for u in unexpected[:10]:
        print("UNEXPECTED:", u)
    for x in slow[:10]:
        print("SLOW:", x)
    print(f"cases: {cases} (seeds {args.seed}..{args.seed + args.workers - 1}, {args.workers} processes) "
          f"in {elapsed:.0f} s")
    print("calls: " + ", ".join(f"{k} {v}" for k, v in sorted(calls.items())))
    print("outcomes: " + ", ".join(f"{k} {v}" for k, v in sorted(expected.items())))
    print(f"unexpected exceptions: {len(unexpected)} (must be 0)")
    print(f"calls over {SLOW_SECONDS:g} s: {len(slow)} (must be 0); "
          f"slowest {max(p['slowest'] for p in parts):.2f} s")
    print(f"peak memory (ru_maxrss, per process): {peak:.0f} MB (after loading "
          f"{max(p['base'] for p in parts):.0f} MB; bound {args.max_rss_mb:g} MB)")
    ok = not unexpected and not slow and peak <= args.max_rss_mb
    print("OK" if ok else "FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
