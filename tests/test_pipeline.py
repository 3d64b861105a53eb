"""converter/pipeline.py: the one read -> plan -> realise -> write sequence the CLI and the server use."""

from __future__ import annotations

import json

import pytest

from converter import pipeline
from converter.dictionary import load_dictionary
from converter.gloss import GlossRef
from converter.gltf import read_glb
from converter.limits import MAX_FPS, LimitExceeded

MMS = "maingloss,duration,transition\nINDEX,0.4,0.2\n<HOLD>,0.3,0\nNICHT,0.5,0.2\n"


@pytest.fixture(scope="module")
def dictionary():
    return load_dictionary()


def test_check_reads_and_plans_and_reports_instead_of_raising(dictionary) -> None:
    ok = pipeline.check(MMS, dictionary)
    assert ok.ok and [r.text for r in ok.plan.rows] == ["INDEX", "<HOLD>", "NICHT"]
    bad = pipeline.check("maingloss,duration\nINDEX,abc\n", dictionary)
    assert not bad.ok and bad.errors[0].code == "bad-number" and bad.errors[0].column == "duration"


def test_realise_then_write_every_format(dictionary) -> None:
    plan = pipeline.check(MMS, dictionary).plan
    result = pipeline.realise(plan, dictionary, pipeline.RealizeOptions(fps=30))
    assert result.motion.fps == 30
    doc = read_glb(pipeline.write(result, "glb", dictionary))
    rows = doc.json["animations"][0]["extras"]["rows"]
    assert [r["caption"] for r in rows] == ["INDEX", None, "NICHT"]  # converter/captions.py: no hold
    assert pipeline.write(result, "bvh", dictionary).startswith(b"HIERARCHY")
    assert isinstance(json.loads(pipeline.write(result, "json", dictionary)), (dict, list))


def test_the_frame_rate_and_frame_limits(dictionary) -> None:
    plan = pipeline.check(MMS, dictionary).plan
    with pytest.raises(ValueError, match="between 1 and"):
        pipeline.realise(plan, dictionary, pipeline.RealizeOptions(fps=MAX_FPS + 1))
    with pytest.raises(LimitExceeded) as info:
        pipeline.realise(plan, dictionary, pipeline.RealizeOptions(fps=60), max_frames=10)
    assert info.value.name == "frames" and info.value.limit == 10 and info.value.actual > 10


def test_sign_plan_is_one_sign_at_its_recorded_length(dictionary) -> None:
    gloss = GlossRef.parse("INDEX")
    plan = pipeline.sign_plan(dictionary, gloss)
    entry = dictionary.entry(gloss)
    assert len(plan.rows) == 1 and plan.rows[0].gloss == gloss
    assert plan.duration == plan.rows[0].end == entry.duration and plan.rows[0].speed == 1.0
    with pytest.raises(KeyError):
        pipeline.sign_plan(dictionary, GlossRef.parse("NO-SUCH-SIGN-XYZ"))
