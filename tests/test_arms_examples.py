"""Arms and hands stay human on every upstream example and every project example, on the demo and the
reference dictionary, measured by bench/bench_arms.py itself (converter/realize/plausibility.py):
no elbow behind the back, no hands through each other or the body, no joint beyond its range, no
swivel flip, wherever the recorded clips do not do so themselves."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import load_bench

from converter.dictionary import load_dictionary
from converter.gloss import GlossRef
from converter.pipeline import check
from converter.realize import realize
from converter.realize.plausibility import measure
from converter.realize.rest import REST_GLOSS
from converter.timeline.planner import PlanOptions


@pytest.fixture(scope="module")
def bench():
    return load_bench("bench_arms")


def test_every_example_on_both_dictionaries(shared_dir, bench):
    rows = bench.measure_all(shared_dir)
    examples = len(bench.example_files(shared_dir))
    assert sum(r["dictionary"] == "demo" for r in rows) == examples  # the demo has every gloss
    assert sum(r["dictionary"] == "reference" for r in rows) >= 20
    failed = [f"{r['case']} ({r['dictionary']}): {r['fails']} {r['ours'].row()}" for r in rows if r["fails"]]
    assert not failed, failed


def test_numbers_the_recorded_hands_of_19_overlap_but_not_when_played(shared_dir):
    """num:19 (Numbers-20-99): the demo clip's two hands pass through each other (the left hand's
    fingers point into the right hand); played, they touch and part."""
    demo = load_dictionary()
    recorded = measure(demo.clip(GlossRef("num", "19")))
    assert recorded.hand_hand > 0.01
    result = check(shared_dir / "mms-examples" / "Numbers-20-99.mms.csv", demo, PlanOptions())
    res = realize(result.plan, demo)
    assert measure(res.motion).hand_hand <= 0.002
    row = next(a for a in res.motion.annotations if a.gloss == "num:19")
    moved = [a for a in res.adjustments if a.reason == "hand-hand" and a.first <= row.end * 60
             and a.last >= row.start * 60]
    assert {a.side for a in moved} == {"dom", "ndom"}  # both hands give way, half each
    for a in moved:  # eased in and out over SPREAD: no pop (never a quarter of the push in one frame)
        assert a.moved[0] < 0.002 and a.moved[-1] < 0.002
        assert np.abs(np.diff(a.moved)).max() < 0.25 * a.shift, a.to_dict()


def test_hands_raised_before_the_first_sign_keep_the_elbows_in_front(shared_dir):
    """HandsRelocAndScaled-NICHT-X3 raises both wrists 15 cm from the rest pose NICHT starts in: the
    lead-in comes from the rest pose, and the elbows bend down and out, not back behind the body."""
    demo = load_dictionary()
    result = check(shared_dir / "mms-examples" / "HandsRelocAndScaled-NICHT-X3.mms.csv", demo, PlanOptions())
    res = realize(result.plan, demo)
    rest = demo.clip(REST_GLOSS)
    np.testing.assert_allclose(res.motion.rotations[0], rest.rotations[0], atol=1e-12)
    report = measure(res.motion)
    assert report.elbow_behind == 0 and report.elbow_depth < 0.005  # at the back plane at most (eased: mm)
    first = res.spans[0][0]
    assert first > 0 and not report.frames_of("elbow_behind").size
