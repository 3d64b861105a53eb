"""converter/realize/pieces.py: a realisation that takes the transitions' and guards' pieces from an
earlier one (after an edit of one row) is the realisation computed from scratch, for every example."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np
import pytest

from converter import pipeline
from converter.dictionary import load_dictionary
from converter.realize.pieces import PieceCache
from converter.realize.rowcache import RowCache

EXAMPLES = Path(__file__).resolve().parent.parent / "web" / "public" / "examples"
RELOC = ["domhandrelocx", "domhandrelocy", "domhandrelocz", "domhandrelocax", "domhandrelocay",
         "domhandrelocaz", "domhandrelocsx", "domhandrelocsy", "domhandrelocsz"]
NEUTRAL = ["0", "0", "0", "0", "0", "0", "1", "1", "1"]
MAX_ROWS = 8  # rows edited per example (spread over it): every example, in a few seconds each


@pytest.fixture(scope="module")
def dictionary():
    return load_dictionary()


def edited(text: str, row: int, y: float) -> str:
    """The MMS with row `row` (1-based) of its hand relocation group moved up by `y` (the group added
    when the file has none)."""
    sep = ";" if ";" in text.splitlines()[0] else ","  # the German spreadsheet's export
    table = list(csv.reader(io.StringIO(text), delimiter=sep))
    head, body = table[0], [r + [""] * (len(table[0]) - len(r)) for r in table[1:] if any(r)]
    if "domhandrelocy" not in head:
        head = head + RELOC
        body = [r + [""] * len(RELOC) for r in body]
    at = [head.index(c) for c in RELOC]
    line = body[row - 1]
    for i, value in zip(at, NEUTRAL, strict=True):
        line[i] = line[i] or value
    line[head.index("domhandrelocy")] = f"{float(line[head.index('domhandrelocy')]) + y:g}"
    out = io.StringIO()
    csv.writer(out, delimiter=sep, lineterminator="\n").writerows([head, *body])
    return out.getvalue()


def same(a, b, what: str) -> None:
    for key in ("rotations", "root_translation", "face"):
        assert np.array_equal(getattr(a.motion, key), getattr(b.motion, key)), f"{what}: {key}"
    assert a.warnings == b.warnings, what
    assert [(x.side, x.reason, x.first, x.last) for x in a.adjustments] == \
        [(x.side, x.reason, x.first, x.last) for x in b.adjustments], what
    for x, y in zip(a.adjustments, b.adjustments, strict=True):
        assert np.array_equal(x.moved, y.moved) and np.array_equal(x.needed, y.needed), what
    assert a.nonmanuals == b.nonmanuals, what


def rows_to_edit(count: int) -> list[int]:
    if count <= MAX_ROWS:
        return list(range(1, count + 1))
    return sorted({round(1 + k * (count - 1) / (MAX_ROWS - 1)) for k in range(MAX_ROWS)})


@pytest.mark.parametrize("name", sorted(p.name for p in EXAMPLES.glob("*.mms.csv")))
def test_an_edit_realised_from_kept_pieces_is_the_full_realisation(dictionary, name) -> None:
    text = (EXAMPLES / name).read_text(encoding="utf-8")
    base = pipeline.check(text, dictionary)
    if base.plan is None:
        pytest.skip(f"{name} does not plan on the demo dictionary")
    rows, pieces = RowCache(), PieceCache()
    pipeline.realise(base.plan, dictionary, cache=rows, pieces=pieces)  # the pieces before the edits
    count = len({r.row for r in base.plan.rows})
    lines = len([line for line in text.splitlines() if line.strip()]) - 1
    assert count <= lines
    hits = pieces.hits
    for row in rows_to_edit(lines):
        for y in (3.0, -2.0):  # two values: the second edit finds the first's pieces, not the base's
            plan = pipeline.check(edited(text, row, y), dictionary).plan
            warm = pipeline.realise(plan, dictionary, cache=rows, pieces=pieces)
            same(warm, pipeline.realise(plan, dictionary), f"{name} row {row} y {y}")
    assert pieces.hits > hits  # the pieces were used


def test_a_gap_computed_alone_is_the_gap_computed_with_the_others(dictionary) -> None:
    """The pieces are taken (hits), and a cold cache, a warm one and none give one result."""
    text = (EXAMPLES / "FingerAlphabet.mms.csv").read_text(encoding="utf-8")
    plans = [pipeline.check(edited(text, 2, y), dictionary).plan for y in (3.0, 6.0)]
    pieces = PieceCache()
    first = pipeline.realise(plans[0], dictionary, pieces=pieces)
    assert pieces.hits == 0 and pieces.misses > 40
    misses = pieces.misses
    second = pipeline.realise(plans[1], dictionary, pieces=pieces)
    # row 2's edit reaches its own two gaps' keys and the guards' runs there; the rest are hits
    assert pieces.hits > 0.8 * misses and pieces.misses - misses < 0.2 * misses
    same(second, pipeline.realise(plans[1], dictionary), "warm")
    same(first, pipeline.realise(plans[0], dictionary, pieces=PieceCache()), "cold")


def test_the_pieces_are_bounded_counting_each_entry(dictionary) -> None:
    """Many small pieces (a frame's three overlap depths) are bounded by what they cost, key included."""
    pieces = PieceCache(max_bytes=10_000)
    pieces.bind(dictionary)
    for k in range(1000):
        pieces.put(("depth", k), (np.zeros(3),))
    assert pieces.bytes <= 10_000 and len(pieces) == 10_000 // (24 + PieceCache.ENTRY_BYTES)
    assert pieces.rig(dictionary) is pieces.rig(dictionary)  # built once per dictionary
    pieces.bind(load_dictionary())  # another dictionary: emptied, and its own rig
    assert len(pieces) == 0


@pytest.mark.parametrize("name", ["FingerAlphabet", "HandReloc-INDEX-X9", "TorsoRot-HandReloc-INDEX-X6"])
def test_the_same_on_the_reference_dictionary_mirrored_and_at_another_rate(shared_dir, name) -> None:
    """Another skeleton (upstream's BVH rig, its own rest pose and hand overlaps), a left-handed signer and
    50 fps: the pieces give the full realisation there too."""
    from converter.realize import RealizeOptions

    reference = load_dictionary(shared_dir / "reference" / "upstream" / "dictionary")
    text = (shared_dir / "mms-examples" / f"{name}.mms.csv").read_text(encoding="utf-8")
    options = RealizeOptions(mirror=True, fps=50.0)
    rows, pieces = RowCache(), PieceCache()
    pipeline.realise(pipeline.check(text, reference).plan, reference, options, cache=rows, pieces=pieces)
    for row in rows_to_edit(len([line for line in text.splitlines() if line.strip()]) - 1)[:4]:
        plan = pipeline.check(edited(text, row, 3.0), reference).plan
        same(pipeline.realise(plan, reference, options, cache=rows, pieces=pieces),
             pipeline.realise(plan, reference, options), f"{name} row {row}")
    assert pieces.hits > 0
