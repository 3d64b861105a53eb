"""`mms-player avatar info`: what it prints, and clear errors for bad files."""

from __future__ import annotations

import json

from converter.avatar import avatar_path, load_avatar_skeleton
from converter.face import ARKIT_BLENDSHAPES
from mms_player.cli import main


def test_info_json_lists_joints_roles_and_morphs(capsys):
    assert main(["avatar", "info", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    skel = load_avatar_skeleton()
    assert info["path"] == str(avatar_path().resolve())
    assert info["size_bytes"] == avatar_path().stat().st_size
    assert [j["name"] for j in info["joints"]] == list(skel.names)
    roles = {j["name"]: j["role"] for j in info["joints"]}
    assert roles["hand_l"] == "leftHand" and roles["upperarm_r"] == "rightUpperArm" and roles["Root"] is None
    assert info["morph_node"] == "Body" and info["morph_targets"] == list(ARKIT_BLENDSHAPES)
    assert info["vertices"] > 5000 and "CC0" in info["copyright"]


def test_info_text_names_the_file_and_counts(capsys):
    assert main(["avatar", "info"]) == 0
    out = capsys.readouterr().out
    assert str(avatar_path().resolve()) in out
    assert "joints:    53" in out and "morph targets on node 'Body': 52" in out
    assert "pelvis" in out and "hips" in out and "jawOpen" in out


def test_info_on_a_missing_or_bad_file_is_a_clear_error(tmp_path, capsys):
    assert main(["avatar", "info", str(tmp_path / "none.glb")]) == 2
    assert "no such avatar file" in capsys.readouterr().err
    bad = tmp_path / "bad.glb"
    bad.write_text("not a model")
    assert main(["avatar", "info", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "bad.glb" in err and "Traceback" not in err
