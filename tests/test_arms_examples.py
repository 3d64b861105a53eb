"""Arms and hands stay human on every upstream example and every project example, on the demo and the
reference dictionary, measured by bench/bench_arms.py itself (converter/realize/plausibility.py):
no elbow behind the back, no hands through each other or the body, no joint beyond its range, no
swivel flip, wherever the recorded clips do not do so themselves."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import load_bench

from converter.dictionary import load_dictionary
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


def test_numbers_the_hands_touch_at_most_and_an_inflection_into_each_other_is_parted():
    """The demo's two-handed numbers (6-10 and every sign built on them) hold the left hand 22 cm from
    the right: as authored, the hands touch at most. An inflection moving the right hand 8 cm towards
    the left (num:19, domhandrelocz) would pass the fingers through each other by about 2 cm; played,
    they touch and part, both hands giving way, eased in and out."""
    demo = load_dictionary()
    for g in demo.glosses():
        if g.cls in ("num", "num-ord"):
            assert measure(demo.clip(g)).hand_hand <= 0.002, g
    head = ("maingloss,duration,transition,domhandrelocx,domhandrelocy,domhandrelocz,domhandrelocax,"
            "domhandrelocay,domhandrelocaz,domhandrelocsx,domhandrelocsy,domhandrelocsz")
    text = f"{head}\nnum:5,0.8,0.3{',' * 9}\nnum:19,1.2,0.3,0,0,8,0,0,0,1,1,1\nnum:5,0.8,0.3{',' * 9}\n"
    result = check(text.encode(), demo, PlanOptions())
    assert result.ok, [str(e) for e in result.errors]
    res = realize(result.plan, demo)
    assert measure(res.motion).hand_hand <= 0.002
    row = next(a for a in res.motion.annotations if a.gloss == "num:19")
    moved = [a for a in res.adjustments if a.reason == "hand-hand" and a.first <= row.end * 60
             and a.last >= row.start * 60]
    assert {a.side for a in moved} == {"dom", "ndom"}  # both hands give way, half each
    for a in moved:  # eased in and out over SPREAD: no pop (never a quarter of the push in one frame)
        assert len(a.needed) and a.shift > 0.005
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


def test_rows_without_inflection_play_exactly_their_recording(shared_dir):
    """The guards act only where our edits make a hand overlap more than the recording does: the
    reference INDEX's hands overlap by 0.8 cm as recorded, and uninflected rows stay their recording
    (compared in the middle of each row, away from the transitions' blends)."""
    from converter.realize.resample import clip_times, sample_many

    ref = shared_dir / "reference" / "upstream"
    dictionary = load_dictionary(ref / "dictionary")
    result = check(ref / "cases" / "HandReloc-INDEX-X9.mms.csv", dictionary,
                   PlanOptions(mode="relative", without_inflection=True))
    assert result.ok, [str(e) for e in result.errors]
    res = realize(result.plan, dictionary)
    assert measure(res.motion).hand_hand > 0.005  # the recording's own overlap, kept
    fps = res.motion.fps
    for row, (first, last) in zip(result.plan.rows, res.spans, strict=True):
        clip = dictionary.clip(row.gloss)
        frames = np.arange(first, last + 1)
        middle = frames[int(0.3 * len(frames)) : int(0.7 * len(frames)) + 1]
        pos = clip_times(middle / fps, row.start, row.end, clip.frames)
        rot, _, _ = sample_many([clip], np.zeros(len(middle), dtype=np.int64), pos)
        np.testing.assert_array_equal(res.motion.rotations[middle], rot)
