"""converter/realize/rowcache.py: the rows an edit did not change come from the cache, and the
realisation is the same with a cold cache, a warm one and none."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from converter import pipeline
from converter.dictionary import load_dictionary
from converter.realize.rowcache import RowCache

EXAMPLES = Path(__file__).resolve().parent.parent / "web" / "public" / "examples"
RELOC = ["domhandrelocx", "domhandrelocy", "domhandrelocz", "domhandrelocax", "domhandrelocay",
         "domhandrelocaz", "domhandrelocsx", "domhandrelocsy", "domhandrelocsz"]


@pytest.fixture(scope="module")
def dictionary():
    return load_dictionary()


def _with_reloc(text: str, row: int, y: float) -> str:
    """The MMS with the hand relocation group, row `row` (1-based) moved up by `y` m."""
    lines = text.strip().splitlines()
    out = [lines[0] + "," + ",".join(RELOC)]
    for k, line in enumerate(lines[1:], start=1):
        out.append(line + ("," + ",".join(["0", str(y), "0", "0", "0", "0", "1", "1", "1"]) if k == row
                           else "," * len(RELOC)))
    return "\n".join(out) + "\n"


def _same(a, b) -> None:
    for key in ("rotations", "root_translation", "face"):
        assert np.array_equal(getattr(a.motion, key), getattr(b.motion, key)), key
    assert a.warnings == b.warnings and a.adjustments == b.adjustments


def test_an_edit_of_one_row_samples_that_row_again_and_nothing_else(dictionary) -> None:
    text = (EXAMPLES / "FingerAlphabet.mms.csv").read_text(encoding="utf-8")
    cache = RowCache()
    plans = [pipeline.check(_with_reloc(text, 2, y), dictionary).plan for y in (0.06, 0.12)]
    first = pipeline.realise(plans[0], dictionary, cache=cache)
    rows = len(cache)
    playing = [r for r in plans[0].rows if not (r.hold or r.gloss is None)]
    assert cache.hits == 0 and rows == cache.misses == len(playing) > 30
    second = pipeline.realise(plans[1], dictionary, cache=cache)
    # the inflection of row 2 changes none of the rows' recordings: every row comes from the cache
    assert cache.hits == rows and cache.misses == rows and len(cache) == rows
    _same(second, pipeline.realise(plans[1], dictionary))  # warm == none
    _same(first, pipeline.realise(plans[0], dictionary, cache=RowCache()))  # cold == warm's first
    assert not np.array_equal(first.motion.rotations, second.motion.rotations)
    # a row retimed is sampled again (and the rows after it, which moved in time)
    slower = pipeline.check(_with_reloc(text.replace("fa:B,0,0,100%", "fa:B,0,0,150%"), 2, 0.12),
                            dictionary).plan
    misses = cache.misses
    _same(pipeline.realise(slower, dictionary, cache=cache), pipeline.realise(slower, dictionary))
    assert cache.misses > misses


def test_the_cache_is_bounded_and_belongs_to_one_dictionary(dictionary) -> None:
    cache = RowCache(max_bytes=1000)
    cache.bind(dictionary)
    for k in range(5):
        cache.put(k, (np.zeros(50), np.zeros(10)))  # 480 bytes each
    assert len(cache) == 2 and cache.bytes == 960 and cache.get(0) is None and cache.get(4) is not None
    cache.get(3)
    cache.put(5, (np.zeros(60),))  # the least recently used (4) goes, 3 was just read
    assert cache.get(3) is not None and cache.get(4) is None
    value = cache.get(5)
    with pytest.raises(ValueError):
        value[0][0] = 1.0  # what a hit hands out cannot be changed by the caller
    cache.put("big", (np.zeros(200),))  # bigger than the whole cache: not kept, nothing evicted
    assert cache.get("big") is None and cache.get(5) is not None
    cache.bind(load_dictionary())  # another dictionary (a fresh load is another object): emptied
    assert len(cache) == 0 and cache.bytes == 0
