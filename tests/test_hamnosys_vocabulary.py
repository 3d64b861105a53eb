"""The HamNoSys vocabulary: the committed folder, its rebuild, its plausibility and agreement with the
SignWriting transcriptions, SiGML import, and what the API shows of it."""

from __future__ import annotations

import filecmp
import subprocess
import sys

import pytest

from converter.dictionary import load_dictionary
from converter.dictionary.demo.checks import clip_problems
from converter.hamnosys.synth.body import BodyModel
from converter.hamnosys.synth.checks import body_problems
from converter.hamnosys.vocabulary import ASSET_FOLDER, DURATIONS, Vocabulary, german_words


@pytest.fixture(scope="module")
def vocab():
    return load_dictionary(ASSET_FOLDER)


@pytest.fixture(scope="module")
def wheel():
    from converter.hamnosys.vocabulary import signwriting_wheel

    try:
        return signwriting_wheel()
    except Exception as exc:  # no registry: the rebuild cannot run
        pytest.skip(f"signwriting 0.1.19 wheel not available: {exc}")


def test_the_committed_vocabulary_is_synthetic_and_says_where_each_sign_comes_from(vocab):
    assert vocab.meta["synthetic"] is True and len(vocab) > 1000
    e = vocab.entry(next(g for g in vocab.glosses() if g.name == "SCHLÜSSEL"))
    assert "entry 00658" in e.source and e.extra["hamnosys"] in e.source
    assert e.extra["signwriting"].startswith("M") and e.extra["words"] == ["schlüssel"]
    assert e.extra["description"]


def test_german_words_drop_variant_suffixes():
    assert german_words(["GUTEN_MORGEN_1", "KÄSE(DIALEKT)", "ÄGYPTEN_INT", "ENTE_B"]) == [
        "guten morgen",
        "käse",
        "ägypten",
        "ente",
    ]


def test_every_committed_clip_is_plausible(vocab):
    v = Vocabulary()
    body = BodyModel.load()
    bad = {}
    for g in vocab.glosses():
        clip = vocab.clip(g)
        problems = clip_problems(clip, v.rest, DURATIONS) + body_problems(clip, body)
        if problems:
            bad[str(g)] = problems
    assert not bad, list(bad.items())[:5]


@pytest.fixture(scope="module")
def built(tmp_path_factory, wheel):
    """One in-process build (about 40 s): the folder and the per-entry results."""
    from converter.hamnosys.vocabulary import build_vocabulary

    return build_vocabulary(tmp_path_factory.mktemp("vocab") / "hamnosys", wheel)


def test_the_build_reproduces_the_committed_folder(built):
    out, _ = built
    cmp = filecmp.dircmp(out, ASSET_FOLDER)
    assert not cmp.left_only and not cmp.right_only and not cmp.diff_files
    clips = filecmp.dircmp(out / "clips", ASSET_FOLDER / "clips")
    assert not clips.left_only and not clips.right_only and not clips.diff_files


def test_coverage_and_agreement_with_signwriting_stay_at_the_measured_level(vocab, built):
    """Regression guards a little below the figures in docs/hamnosys.md (bench/bench_hamnosys.py)."""
    _, results = built
    n = len(results)
    assert n == 1364
    assert sum(r.parsed for r in results) / n >= 0.90
    assert sum(r.ok for r in results) / n >= 0.79
    entries = {e.extra["entry"]: e for e in (vocab.entry(g) for g in vocab.glosses())}
    pairs = [
        (
            e.extra["handshape_class"],
            e.extra["signwriting_class"],
            e.extra["palm_seen"],
            e.extra["signwriting_palm_seen"],
        )
        for e in entries.values()
        if e.extra.get("signwriting_class")
    ]
    assert sum(a == b for a, b, _, _ in pairs) / len(pairs) >= 0.78
    assert sum(c == d for _, _, c, d in pairs) / len(pairs) >= 0.62


SIGML = """<sigml><hns_sign gloss="HAUS"><hamnosys_manual><hamsymmlr/><hamflathand/><hamextfingeruo/>
<hampalml/><hamshoulders/><hamtouch/><hammoved/><hammover/></hamnosys_manual></hns_sign></sigml>"""


def test_dictionary_import_sigml_writes_a_loadable_synthetic_dictionary(tmp_path):
    src = tmp_path / "haus.sigml"
    src.write_text(SIGML, encoding="utf-8")
    out = tmp_path / "out"
    run = subprocess.run(
        [sys.executable, "-m", "mms_player.cli", "dictionary", "import", str(src), "-o", str(out)],
        capture_output=True,
        text=True,
    )
    assert run.returncode == 0, run.stderr
    d = load_dictionary(out)
    assert [str(g) for g in d.glosses()] == ["HAUS"] and d.meta["synthetic"] is True
    assert d.clip(d.glosses()[0]).frames > 10


def test_dictionary_import_of_bad_sigml_is_a_clear_error(tmp_path):
    src = tmp_path / "bad.sigml"
    src.write_text("<sigml><hns_sign><hamnosys_manual><hamflat/></hamnosys_manual></hns_sign></sigml>")
    run = subprocess.run(
        [sys.executable, "-m", "mms_player.cli", "dictionary", "import", str(src), "-o", str(tmp_path / "o")],
        capture_output=True,
        text=True,
    )
    assert run.returncode == 2 and "hamflat" in run.stderr and "line 1" in run.stderr
    assert "Traceback" not in run.stderr


def test_api_dictionary_carries_the_notation(tmp_path):
    from server import close_app, create_app

    app = create_app({"work_dir": str(tmp_path), "dictionary": str(ASSET_FOLDER)})
    try:
        data = app.test_client().get("/api/dictionary").get_json()
    finally:
        close_app(app)
    item = next(g for g in data["glosses"] if g["gloss"] == "SCHLÜSSEL")
    assert item["hamnosys"] and item["signwriting"].startswith("M") and item["words"] == ["schlüssel"]
    assert item["hamnosys_names"].startswith("finger2 ")
