"""`mms-player realize`: outputs by extension, errors with row/column and exit 2."""

import json

import pytest

from converter.bvh import read_bvh
from converter.writers.gltf_pack import read_glb
from mms_player.cli import main

MMS = "maingloss,duration,transition,headrotx,headroty,headrotz\nINDEX,0.8,0.2,,,\nNICHT,0.6,0.3,0,0.3,0\n"


@pytest.fixture
def mms(tmp_path):
    path = tmp_path / "s.mms.csv"
    path.write_text(MMS)
    return path


def test_glb_by_default_on_the_demo_dictionary(tmp_path, mms, capsys):
    out = tmp_path / "s.glb"
    assert main(["realize", str(mms), "-o", str(out)]) == 0
    doc, _ = read_glb(out.read_bytes())
    rows = doc["animations"][0]["extras"]["rows"]
    assert [r["gloss"] for r in rows] == ["INDEX", "NICHT"]
    assert rows[1]["inflections"] == ["headrot"]
    assert "frames" in capsys.readouterr().out


def test_json_and_fps_and_mirror(tmp_path, mms):
    out = tmp_path / "s.json"
    assert main(["realize", str(mms), "-o", str(out), "--fps", "30", "--mirror"]) == 0
    data = json.loads(out.read_text())
    assert abs(float(data["samplingRate"]) - 1 / 30) < 1e-12


def test_embed_avatar_makes_a_file_with_the_mesh(tmp_path, mms):
    out = tmp_path / "s.glb"
    assert main(["realize", str(mms), "-o", str(out), "--embed-avatar"]) == 0
    doc, _ = read_glb(out.read_bytes())
    assert doc.get("skins") and doc["animations"][0]["name"] == "mms"


def test_unknown_gloss_exits_2_naming_row_and_column(tmp_path, capsys):
    bad = tmp_path / "bad.mms.csv"
    bad.write_text("maingloss,duration\nINDEX,0.5\nNOPE-NOPE,0.5\n")
    assert main(["realize", str(bad), "-o", str(tmp_path / "x.glb")]) == 2
    err = capsys.readouterr().err
    assert "row 2" in err and "maingloss" in err
    assert not (tmp_path / "x.glb").exists()


def test_bad_output_type_and_fps(tmp_path, mms, capsys):
    assert main(["realize", str(mms), "-o", str(tmp_path / "x.xyz")]) == 2
    assert main(["realize", str(mms), "-o", str(tmp_path / "x.glb"), "--fps", "0"]) == 2
    assert main(["realize", str(tmp_path / "missing.csv"), "-o", str(tmp_path / "x.glb")]) == 2
    err = capsys.readouterr().err
    assert "unknown output type" in err and "--fps" in err and "no such file" in err


def test_bvh_on_the_reference_rig(shared_dir, tmp_path):
    ref = shared_dir / "reference" / "upstream"
    out = tmp_path / "r.bvh"
    case = ref / "cases" / "HandReloc-INDEX-X9.mms.csv"
    assert main(["realize", str(case), "--dictionary", str(ref / "dictionary"), "-o", str(out)]) == 0
    ours = read_bvh(out)
    theirs = read_bvh(ref / "cases" / "HandReloc-INDEX-X9.bvh")
    assert ours.skeleton.names == theirs.skeleton.names
    assert ours.format.up == theirs.format.up
    assert abs(ours.motion.fps - 60) < 1e-6


def test_bad_dictionary_folder_exits_2(tmp_path, mms, capsys):
    args = ["realize", str(mms), "-o", str(tmp_path / "x.glb"), "--dictionary", str(tmp_path / "nope")]
    assert main(args) == 2
    assert "nope" in capsys.readouterr().err
