"""`mms-player dictionary list|info|import|build-demo` (in-process, through the real parser)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from converter.dictionary import load_dictionary
from converter.dictionary.load import DEMO_DICTIONARY
from converter.gloss import GlossRef
from mms_player.cli import main


def _run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_list_json_shape(capsys) -> None:
    code, out, _ = _run(capsys, "dictionary", "list", "--json")
    assert code == 0
    data = json.loads(out)
    assert data["synthetic"] is False and data["count"] == len(data["glosses"]) >= 102
    a = next(g for g in data["glosses"] if g["gloss"] == "fa:A")
    assert a["id"] == "A" and a["class"] == "fa" and a["frames"] == round(a["duration"] * 60) + 1
    # the built-in stack: recorded letters (with their provenance) over the synthetic demo
    assert a["recorded"] is True and a["dictionary"] == "fingerspelling-gsg"
    assert a["source"]["package"] == "spoken-to-signed" and a["source"]["version"] == "0.4.0"
    assert a["source"]["file"].endswith(".pose") and a["licence"].startswith("MIT")
    sch = next(g for g in data["glosses"] if g["gloss"] == "fa:SCH")
    assert sch["recorded"] is False and sch["dictionary"] == "demo-dgs" and sch["source"]["text"]
    assert sum(g["recorded"] for g in data["glosses"]) == 30


def test_list_table_says_recorded_or_synthetic(capsys) -> None:
    code, out, _ = _run(capsys, "dictionary", "list")
    assert code == 0 and "KOMMEN(-von-hinten)" in out and "(30 recorded, " in out
    code, out, _ = _run(capsys, "dictionary", "list", "--dictionary", str(DEMO_DICTIONARY))
    assert code == 0 and "SYNTHETIC" in out and "0 recorded" in out


def test_info_json(capsys) -> None:
    code, out, _ = _run(capsys, "dictionary", "info", "NICHT", "--json")
    assert code == 0
    info = json.loads(out)
    assert info["gloss"] == "NICHT" and info["face"] is True and "head" in info["moving"]
    assert "clip_path" not in info  # no file paths leak out


@pytest.mark.parametrize("gloss", ["../../etc/passwd", "fa:AA", "/etc/passwd"])
def test_info_unknown_gloss_is_a_clear_error(capsys, gloss: str) -> None:
    code, out, err = _run(capsys, "dictionary", "info", gloss)
    assert code == 2 and out == ""
    assert "is not in dictionary" in err and "Traceback" not in err


def test_missing_dictionary_folder(capsys, tmp_path: Path) -> None:
    code, _, err = _run(capsys, "dictionary", "list", "--dictionary", str(tmp_path / "nope"))
    assert code == 2 and "no such dictionary folder" in err


def test_import_bvh_folder_round_trip(capsys, tmp_path: Path) -> None:
    from converter.bvh import write_bvh

    demo = load_dictionary()
    src = tmp_path / "bvh"
    for g in (GlossRef("fa", "B"), GlossRef("signs", "INDEX")):
        (src / g.cls).mkdir(parents=True, exist_ok=True)
        (src / g.cls / f"{g.name}.bvh").write_text(write_bvh(demo.clip(g)))
    code, out, err = _run(capsys, "dictionary", "import", str(src), "-o", str(tmp_path / "ours"))
    assert code == 0, err
    ours = load_dictionary(tmp_path / "ours")
    assert set(ours.glosses()) == {GlossRef("fa", "B"), GlossRef("signs", "INDEX")}
    order = [ours.skeleton.index(n) for n in demo.skeleton.names]  # BVH lists joints depth first
    for g in ours.glosses():
        _, want = demo.clip(g).world()
        _, got = ours.clip(g).world()
        assert np.abs(got[:, order] - want).max() < 1e-3  # BVH text precision + our quantisation


def test_import_rejects_a_non_folder(capsys, tmp_path: Path) -> None:
    code, _, err = _run(capsys, "dictionary", "import", str(tmp_path / "none"), "-o", str(tmp_path / "x"))
    assert code == 2 and "not a folder" in err


def test_build_demo_to_a_folder(capsys, tmp_path: Path) -> None:
    code, out, _ = _run(capsys, "dictionary", "build-demo", "-o", str(tmp_path / "demo"))
    assert code == 0 and "102 glosses" in out
    assert len(load_dictionary(tmp_path / "demo")) == 102


def test_import_with_a_user_rig_profile(capsys, tmp_path: Path) -> None:
    """A rig whose bone names no built-in profile knows imports with --rig-profile FILE."""
    import re

    from converter.bvh import write_bvh

    demo = load_dictionary()
    text = write_bvh(demo.clip(GlossRef("fa", "B")))
    text = re.sub(r"^(\s*(?:ROOT|JOINT)) (\S+)", r"\1 zz_\2", text, flags=re.M)  # unknown names
    (tmp_path / "bvh" / "fa").mkdir(parents=True)
    (tmp_path / "bvh" / "fa" / "B.bvh").write_text(text)
    code, _, err = _run(capsys, "dictionary", "import", str(tmp_path / "bvh"), "-o", str(tmp_path / "a"))
    assert code == 2 and "--rig-profile" in err
    profile = tmp_path / "zz.json"
    roles = {r: f"zz_{j}" for r, j in demo.skeleton.roles.items()}
    profile.write_text(json.dumps({"name": "zz", "roles": roles}))
    code, _, err = _run(capsys, "dictionary", "import", str(tmp_path / "bvh"), "-o", str(tmp_path / "b"),
                        "--rig-profile", str(profile))
    assert code == 0, err
    ours = load_dictionary(tmp_path / "b")
    assert ours.skeleton.roles["rightHand"] == "zz_hand_r"
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    code, _, err = _run(capsys, "dictionary", "import", str(tmp_path / "bvh"), "-o", str(tmp_path / "c"),
                        "--rig-profile", str(bad))
    assert code == 2 and "not a JSON rig profile" in err and "Traceback" not in err
