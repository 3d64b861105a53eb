"""The fuzz campaign of bench/bench_fuzz.py at a small budget: check, realize, every writer and the HTTP
routes (Flask's test client) on grammar-made MMS files, with a fixed seed and through hypothesis
(derandomized: the same examples every run). Every case must end in a result or an expected error.
The bench runs the same campaign at 100,000 cases (figures in docs/performance.md)."""

from __future__ import annotations

import pytest
from conftest import load_bench
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

fuzz = load_bench("bench_fuzz")


class HypothesisChooser:
    """The grammar's choices drawn by hypothesis (so a failure shrinks to a small MMS)."""

    def __init__(self, data: st.DataObject) -> None:
        self.data = data

    def integer(self, lo: int, hi: int) -> int:
        return self.data.draw(st.integers(lo, hi))


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    return fuzz.make_campaign(http=True, work_dir=str(tmp_path_factory.mktemp("fuzz-video")))


def _report(tally) -> str:
    return "\n".join(tally.unexpected[:3] + tally.slow[:3])


def test_a_seeded_campaign_reaches_every_entry_point_without_an_unexpected_error(campaign) -> None:
    campaign.realize_every, campaign.http_every = 3, 8
    tally = fuzz.run_random(campaign, 160, seed=20261221)
    assert not tally.unexpected and not tally.slow, _report(tally)
    # the grammar must keep reaching the deep entry points, or the campaign tests nothing
    assert tally.expected["invalid"] > 20 and tally.expected["realised"] >= 8
    assert all(tally.calls[f"write {fmt}"] > 0 for fmt in fuzz.FORMATS)
    assert sum(n for k, n in tally.calls.items() if k.startswith("http ")) >= 16
    assert tally.expected["http 200"] > 0 and tally.expected["http 400"] > 0


@settings(max_examples=25, derandomize=True, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(data=st.data())
def test_hypothesis_drawn_mms_never_raise_unexpectedly(campaign, data) -> None:
    campaign.realize_every, campaign.http_every = 1, 1  # every case goes deep: draws depend on nothing else
    before = len(campaign.tally.unexpected), len(campaign.tally.slow)
    c = HypothesisChooser(data)
    campaign.run(c, fuzz.mms_bytes(c, campaign.vocabulary))
    assert (len(campaign.tally.unexpected), len(campaign.tally.slow)) == before, _report(campaign.tally)
