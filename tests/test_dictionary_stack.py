"""Stacked dictionaries (first match wins, lower layers retargeted or refused), per-entry provenance,
old indexes still read, and the stack on the command line and in GET /api/dictionary."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from converter.dictionary import DictionaryError, Source, load_dictionaries, load_dictionary
from converter.dictionary.load import BUILTIN, DEMO_DICTIONARY, FINGERSPELLING_GSG
from converter.dictionary.store import ClipRecord, write_dictionary
from converter.gloss import GlossRef
from converter.skeleton import Skeleton
from mms_player.cli import main

ROOT = Path(__file__).resolve().parent.parent
A, B, INDEX = GlossRef("fa", "A"), GlossRef("fa", "B"), GlossRef("signs", "INDEX")


def _small(folder: Path, glosses: list[GlossRef], skeleton: Skeleton | None = None, **meta) -> Path:
    """A dictionary of demo clips (optionally moved onto another skeleton)."""
    from converter.retarget import retarget

    demo = load_dictionary(DEMO_DICTIONARY)
    clips = []
    for g in glosses:
        m = demo.clip(g)
        clips.append(ClipRecord(g, m if skeleton is None else retarget(m, skeleton), source=f"mine {g}"))
    write_dictionary(folder, skeleton or demo.skeleton, clips, {"name": folder.name, **meta})
    return folder


def _scaled(sk: Skeleton, k: float, roles: bool = True) -> Skeleton:
    return Skeleton(tuple(f"x_{n}" for n in sk.names), sk.parents, sk.offsets * k, sk.rest_rotations,
                    {r: f"x_{j}" for r, j in sk.roles.items()} if roles else {}, name="scaled")


def test_builtin_stack_is_recorded_letters_over_the_demo() -> None:
    d = load_dictionaries()
    assert d.meta["layers"][:2] == ["fingerspelling-gsg", "demo-dgs"] and len(d) >= 102
    a, sch, idx = d.entry(A), d.entry(GlossRef("fa", "SCH")), d.entry(INDEX)
    assert a.recorded and a.extra["dictionary"] == "fingerspelling-gsg"
    assert a.source.package == "spoken-to-signed" and a.source.version == "0.4.0"
    assert not sch.recorded and sch.extra["dictionary"] == "demo-dgs"
    assert not idx.recorded and idx.source.text
    assert load_dictionary().meta["layers"] == d.meta["layers"]  # the default everywhere
    recorded = {str(e.gloss) for e in d.entries() if e.recorded}
    assert recorded == {f"fa:{x}" for x in [*"ABCDEFGHIJKLMNOPQRSTUVWXYZ", "AUM", "OUM", "UUM", "SS"]}
    assert np.array_equal(d.clip(A).rotations, load_dictionary(FINGERSPELLING_GSG).clip(A).rotations)


def test_first_match_wins_and_builtin_below_a_user_folder(tmp_path: Path) -> None:
    mine = _small(tmp_path / "mine", [A])
    d = load_dictionaries([mine, BUILTIN])
    assert d.entry(A).extra["dictionary"] == "mine" and str(d.entry(A).source) == "mine fa:A"
    assert d.entry(B).extra["dictionary"] == "fingerspelling-gsg"
    assert d.entry(INDEX).extra["dictionary"] == "demo-dgs"
    assert len(load_dictionaries([mine])) == 1


def test_lower_layer_on_another_skeleton_is_retargeted(tmp_path: Path) -> None:
    demo = load_dictionary(DEMO_DICTIONARY)
    other = _small(tmp_path / "big", [INDEX], _scaled(demo.skeleton, 1.1))
    d = load_dictionaries([DEMO_DICTIONARY, other])  # INDEX from the demo
    d2 = load_dictionaries([_small(tmp_path / "top", [A]), other])
    clip = d2.clip(INDEX)
    assert clip.skeleton is d2.skeleton and d2.skeleton.names == demo.skeleton.names
    # retargeted back by roles: the same joint rotations as the demo's own clip
    want = demo.clip(INDEX).rotations
    dot = np.abs(np.sum(clip.rotations * want, axis=-1))
    assert np.degrees(2 * np.arccos(np.clip(dot, 0, 1))).max() < 1.0
    assert d.entry(INDEX).extra["dictionary"] == "demo-dgs"


def test_lower_layer_without_shared_roles_is_refused(tmp_path: Path) -> None:
    demo = load_dictionary(DEMO_DICTIONARY)
    bare = _scaled(demo.skeleton, 1.0, roles=False)
    folder = tmp_path / "bare"
    m = demo.clip(INDEX)
    from converter.motion import Motion

    write_dictionary(folder, bare, [ClipRecord(INDEX, Motion(bare, m.fps, m.rotations, m.root_translation,
                                                              m.face))], {"name": "bare"})
    with pytest.raises(DictionaryError, match="bare.*share no joint roles"):
        load_dictionaries([DEMO_DICTIONARY, folder])


def test_old_index_without_per_entry_fields_still_reads(tmp_path: Path) -> None:
    folder = _small(tmp_path / "old", [A, B], synthetic=True)
    index = json.loads((folder / "index.json").read_text(encoding="utf-8"))
    for e in index["entries"]:
        del e["recorded"]
    (folder / "index.json").write_text(json.dumps(index), encoding="utf-8")
    d = load_dictionary(folder)
    assert all(not e.recorded for e in d.entries())  # from the dictionary-level synthetic flag
    assert d.entry(A).source == Source(text="mine fa:A")
    index["synthetic"] = False
    (folder / "index.json").write_text(json.dumps(index), encoding="utf-8")
    assert all(e.recorded for e in load_dictionary(folder).entries())
    index["entries"][0]["recorded"] = "yes"
    (folder / "index.json").write_text(json.dumps(index), encoding="utf-8")
    with pytest.raises(DictionaryError, match=r"entries\[0\].*'recorded'"):
        load_dictionary(folder)


def test_cli_stacks_dictionaries(capsys, tmp_path: Path) -> None:
    mine = _small(tmp_path / "mine", [A], synthetic=True)
    code = main(["dictionary", "info", "fa:A", "--dictionary", str(mine), "--dictionary", BUILTIN, "--json"])
    info = json.loads(capsys.readouterr().out)
    assert code == 0 and info["dictionary"] == "mine" and info["recorded"] is False
    code = main(["dictionary", "info", "fa:B", "--dictionary", str(mine), "--dictionary", BUILTIN, "--json"])
    info = json.loads(capsys.readouterr().out)
    assert code == 0 and info["dictionary"] == "fingerspelling-gsg" and info["recorded"] is True
    assert info["source"]["file"].startswith("spoken_to_signed/assets/fingerspelling_lexicon/gsg/")
    mms = tmp_path / "t.mms.csv"
    mms.write_text("maingloss,duration\nfa:A,1\nINDEX,1\n", encoding="utf-8")
    assert main(["check", str(mms), "--dictionary", str(mine)]) == 2  # INDEX is not in mine alone
    capsys.readouterr()
    assert main(["check", str(mms), "--dictionary", str(mine), "--dictionary", str(DEMO_DICTIONARY)]) == 0
    out = tmp_path / "t.glb"
    args = ["--dictionary", str(mine), "--dictionary", BUILTIN]
    assert main(["realize", str(mms), "-o", str(out), *args]) == 0
    assert out.stat().st_size > 1000


def test_fingerspelling_fallback_uses_the_recorded_letters() -> None:
    from converter.pipeline import check
    from converter.realize import realize
    from converter.timeline.result import PlanOptions

    d = load_dictionaries()
    result = check(b"maingloss,duration\nBAD,1\n", d, PlanOptions(unknown="fingerspell"))
    assert result.ok, [str(e) for e in result.errors]
    spelled = [r.gloss for r in result.plan.rows]
    assert spelled == [B, A, GlossRef("fa", "D")]
    assert all(d.entry(g).recorded for g in spelled)
    motion = realize(result.plan, d).motion
    assert np.isfinite(motion.rotations).all()


def test_api_dictionary_says_recorded_or_synthetic_and_the_source() -> None:
    from server import close_app, create_app

    app = create_app({})
    try:
        data = app.test_client().get("/api/dictionary").get_json()
    finally:
        close_app(app)
    assert data["layers"][:2] == ["fingerspelling-gsg", "demo-dgs"] and data["recorded"] == 30
    by = {g["gloss"]: g for g in data["glosses"]}
    assert by["fa:A"]["recorded"] is True and by["fa:A"]["source"]["package"] == "spoken-to-signed"
    assert by["fa:A"]["licence"].startswith("MIT") and by["fa:A"]["dictionary"] == "fingerspelling-gsg"
    assert by["fa:SCH"]["recorded"] is False and by["fa:SCH"]["source"]["text"]


def test_server_config_takes_several_dictionaries(tmp_path: Path) -> None:
    from server import close_app, create_app

    mine = _small(tmp_path / "mine", [A])
    app = create_app({"dictionary": [str(mine), str(DEMO_DICTIONARY)]})
    try:
        data = app.test_client().get("/api/dictionary").get_json()
    finally:
        close_app(app)
    assert data["layers"] == ["mine", "demo-dgs"]
    assert {g["gloss"]: g["dictionary"] for g in data["glosses"]}["fa:A"] == "mine"
