"""Rig profiles: built-in files, detection from bone names, applying roles, user profile files."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from converter.avatar.mpfb_rig import GAME_ENGINE_ROLES
from converter.rigs import (
    NO_PROFILE,
    RigProfile,
    RigProfileError,
    apply_profile,
    builtin_profile,
    builtin_profiles,
    detect_profile,
    load_profile,
)
from converter.roles import ROLES
from converter.skeleton import Skeleton

AVATAR = Path(__file__).resolve().parent.parent / "assets" / "avatar" / "skeleton.json"
UPSTREAM_EXTRA = ["Bone_Root", "Bone"] + [f"Bone_{s}_Finger{k}" for s in "LR" for k in range(1, 5)]


def test_builtin_profiles() -> None:
    names = {p.name for p in builtin_profiles()}
    assert names == {"mpfb-game-engine", "upstream-avasag", "mixamo", "vrm"}
    for p in builtin_profiles():
        assert set(p.roles) <= set(ROLES)
    assert dict(builtin_profile("mpfb-game-engine").roles) == GAME_ENGINE_ROLES
    assert set(builtin_profile("vrm").roles) == set(ROLES)


def test_upstream_profile_matches_the_brief() -> None:
    up = builtin_profile("upstream-avasag").roles
    assert up["hips"] == "Bone_Pelvis" and up["upperChest"] == "Bone_Spine2" and up["chest"] == "Bone_Spine1"
    assert up["leftThumbMetacarpal"] == "Bone_L_Finger0" and up["leftThumbDistal"] == "Bone_L_Finger02"
    assert up["rightLittleProximal"] == "Bone_R_Finger41" and up["rightIndexDistal"] == "Bone_R_Finger13"
    assert up["leftLowerArm"] == "Bone_L_Forearm"
    assert not set(up.values()) & set(UPSTREAM_EXTRA)  # metacarpals and the root bones have no role


def test_upstream_profile_against_rig_json(shared_dir: Path) -> None:
    rig = json.loads((shared_dir / "reference" / "upstream" / "rig.json").read_text())
    names = [b["name"] for b in rig["bones"]]
    prof = detect_profile(names)
    assert prof.name == "upstream-avasag"
    assert set(prof.roles.values()) <= set(names)
    assert sorted(set(names) - set(prof.roles.values())) == sorted(UPSTREAM_EXTRA)


@pytest.mark.parametrize("prefix", ["mixamorig:", "mixamorig1:", "mixamorig_", ""])
def test_detect_mixamo_with_any_prefix(prefix: str) -> None:
    bones = [b.split(":", 1)[1] for b in builtin_profile("mixamo").roles.values()]
    names = [prefix + b for b in bones] + [prefix + "HeadTop_End"]
    prof = detect_profile(names)
    assert prof.name == "mixamo"
    roles = prof.resolve(names)
    assert (
        roles["leftLowerArm"] == prefix + "LeftForeArm"
        and roles["rightLittleDistal"] == prefix + "RightHandPinky3"
    )


def test_detect_partial_and_unknown_rigs() -> None:
    assert detect_profile(["Hips", "Spine", "Neck", "Head", "LeftArm", "RightArm"]).name == "mixamo"
    assert detect_profile(["hips", "spine", "head", "leftHand", "rightHand"]).name == "vrm"
    assert detect_profile(["a", "b", "c"]) is NO_PROFILE
    assert detect_profile(["Head", "Neck"]) is NO_PROFILE  # too few to tell


def test_apply_profile_to_the_avatar() -> None:
    skel = Skeleton.load(AVATAR)
    bare = Skeleton(skel.names, skel.parents, skel.offsets, skel.rest_rotations)
    prof = detect_profile(bare.names)
    assert prof.name == "mpfb-game-engine"
    done = apply_profile(bare, prof)
    assert dict(done.roles) == dict(skel.roles) and done.names == skel.names
    assert done.role_index("leftHand") == skel.index("hand_l")


def test_user_profile_file(tmp_path: Path) -> None:
    f = tmp_path / "myrig.json"
    f.write_text(
        json.dumps(
            {
                "name": "myrig",
                "axes": {"up": "+Z"},
                "unit": 0.01,
                "roles": {"hips": "pelvis_jnt", "head": "head_jnt", "neck": "neck_jnt"},
            }
        )
    )
    prof = load_profile(f)
    assert (prof.name, prof.up, prof.unit) == ("myrig", "+Z", 0.01)
    assert detect_profile(["PELVIS_JNT", "head_jnt", "neck_jnt", "x"], candidates=[prof]).name == "myrig"
    assert RigProfile.from_dict(prof.to_dict()).roles == prof.roles


@pytest.mark.parametrize(
    "content,fragment",
    [
        ("{not json", "not a JSON rig profile"),
        ('{"roles": {}}', "field 'roles' must be a non-empty object"),
        ('{"roles": {"leftElbow": "x"}}', "unknown VRM roles ['leftElbow']"),
        ('{"roles": {"hips": ""}}', "bone names must be non-empty"),
        ('{"roles": {"hips": "h"}, "axes": {"up": "up"}}', "field 'axes.up'"),
        ('{"roles": {"hips": "h"}, "unit": -1}', "field 'unit'"),
        ('{"roles": {"hips": "h"}, "strip_prefix": "("}', "field 'strip_prefix'"),
    ],
)
def test_bad_profile_files(tmp_path: Path, content: str, fragment: str) -> None:
    f = tmp_path / "bad.json"
    f.write_text(content)
    with pytest.raises(RigProfileError) as err:
        load_profile(f)
    assert fragment in str(err.value) and "bad.json" in str(err.value)
    with pytest.raises(RigProfileError, match="cannot read"):
        load_profile(tmp_path / "missing.json")
