"""The built-in demo dictionary: every example gloss, every clip plausible, the build reproduces it."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy.spatial.transform import Rotation

from converter.dictionary import load_dictionary
from converter.dictionary.demo import build_demo
from converter.dictionary.demo.checks import MAX_DURATION, MIN_DURATION, clip_problems
from converter.dictionary.demo.handshapes import HANDSHAPES, SW_REF
from converter.dictionary.load import BUILTIN_LAYERS, DEMO_DICTIONARY, FINGERSPELLING_GSG
from converter.face import FACE_INDEX
from converter.gloss import HOLD, GlossRef

ROOT = Path(__file__).resolve().parent.parent
GLOSS_LIST = ROOT / "assets" / "dictionary" / "example-glosses.txt"
GLOSS_COLUMNS = ("maingloss", "domarm", "ndomarm", "domgloss", "ndomgloss")


@pytest.fixture(scope="module")
def demo():
    return load_dictionary(DEMO_DICTIONARY)


@pytest.fixture(scope="module")
def rest(demo):
    return demo.clip(GlossRef("gest", "PAUSENPOSITION"))


def _committed_glosses() -> set[str]:
    lines = GLOSS_LIST.read_text(encoding="utf-8").splitlines()
    return {line.strip() for line in lines if line.strip() and not line.startswith("#")}


def test_demo_is_a_builtin_layer_and_says_it_is_synthetic(demo) -> None:
    assert BUILTIN_LAYERS.index(FINGERSPELLING_GSG) < BUILTIN_LAYERS.index(DEMO_DICTIONARY)
    index = json.loads((DEMO_DICTIONARY / "index.json").read_text(encoding="utf-8"))
    assert index["synthetic"] is True and demo.meta["synthetic"] is True
    assert all(e["recorded"] is False for e in index["entries"])
    assert "not validated by signers" in index["notes"].lower()
    assert index["licence"] and index["fps"] == 60.0
    assert all(e["source"] and e["licence"] and e["description"] for e in index["entries"])
    assert (ROOT / "docs" / "dictionary.md").read_text(encoding="utf-8").lower().count("synthetic") >= 1


def test_lists_all_102_example_glosses(demo) -> None:
    wanted = _committed_glosses()
    assert len(wanted) == 102
    have = {str(g) for g in demo.glosses()}
    assert wanted <= have, sorted(wanted - have)


def test_committed_list_matches_the_shared_examples(shared_dir: Path) -> None:
    named: set[str] = set()
    for f in sorted((shared_dir / "mms-examples").glob("*.csv")):
        table = pd.read_csv(f, dtype=str, skipinitialspace=True)
        table.columns = [c.strip() for c in table.columns]
        for col in GLOSS_COLUMNS:
            if col in table:
                named |= {v.strip() for v in table[col].dropna() if v.strip()}
    named.discard(HOLD)
    assert named == _committed_glosses()


def test_compound_parts_exist(demo) -> None:
    for compound in ("num:1-5-9-7", "num:2-0-2-6", "num:3k-4-0-0"):
        head, _, parts = compound.partition(":")
        for part in parts.split("-"):
            assert GlossRef(head, part) in demo, f"{head}:{part}"


def test_every_clip_passes_the_checks(demo, rest) -> None:
    problems = {}
    for e in demo.entries():
        clip = demo.clip(e.gloss)
        assert clip.fps == 60.0 and clip.frames == e.frames
        assert MIN_DURATION <= e.duration <= MAX_DURATION
        found = clip_problems(clip, rest)
        if found:
            problems[str(e.gloss)] = found
    assert problems == {}


def test_checks_catch_broken_clips(demo, rest) -> None:
    clip = demo.clip(GlossRef("signs", "INDEX"))
    rot = clip.rotations.copy()
    rot[5, 3] = np.nan
    assert any("non-finite" in p for p in clip_problems(clip.with_(rotations=rot), rest))
    rot = clip.rotations.copy()
    rot[5, 3] *= 1.2
    assert any("not unit" in p for p in clip_problems(clip.with_(rotations=rot), rest))
    # The right arm swung straight across the belly: the hand ends inside the torso capsule.
    sk = clip.skeleton
    _, rest_p = sk.rest_world()
    s, e, w = (rest_p[sk.role_index("right" + r)] for r in ("UpperArm", "LowerArm", "Hand"))
    swing = Rotation.align_vectors([[0.0, 1.0, 0.05] - s], [e - s])[0]
    straighten = Rotation.align_vectors([e - s], [w - e])[0]
    rot = sk.rest_pose(clip.frames)
    rot[:, sk.role_index("rightUpperArm")] = swing.as_quat()
    rot[:, sk.role_index("rightLowerArm")] = straighten.as_quat()
    found = clip_problems(clip.with_(rotations=rot), None)
    assert any("inside the torso" in p for p in found), found
    short = clip.with_(rotations=clip.rotations[:10], root_translation=clip.root_translation[:10],
                       face=clip.face[:10])
    assert any("duration" in p for p in clip_problems(short, rest))
    assert any("last frame" in p for p in clip_problems(short, rest))


def test_nicht_shakes_the_head_with_lowered_brows(demo) -> None:
    clip = demo.clip(GlossRef("signs", "NICHT"))
    assert clip.face[:, FACE_INDEX["browDownLeft"]].max() > 0.5
    assert clip.face[:, FACE_INDEX["browDownRight"]].max() > 0.5
    head = clip.rotations[:, clip.skeleton.role_index("head")]
    yaw = Rotation.from_quat(head).as_euler("YXZ", degrees=True)[:, 0]
    assert yaw.max() > 4 and yaw.min() < -4  # turns both ways


def test_two_handed_signs_move_both_arms(demo, rest) -> None:
    left = demo.skeleton.role_index("leftHand")
    for g in ("signs:ZUG", "signs:KOELN", "num:7", "num:10"):
        _, pos = demo.clip(GlossRef.parse(g)).world()
        _, rp = rest.world()
        assert np.linalg.norm(pos[:, left] - rp[0, left], axis=-1).max() > 0.1, g


def test_every_handshape_names_its_source() -> None:
    assert all(h.source for h in HANDSHAPES.values())
    letters = [h for n, h in HANDSHAPES.items() if len(n) == 1 or n == "SCH"]
    assert all(SW_REF in h.source for h in letters if h.name not in ("index",))


def test_build_demo_reproduces_the_committed_dictionary(tmp_path: Path) -> None:
    out = build_demo(tmp_path / "demo")
    ours = json.loads((out / "index.json").read_text(encoding="utf-8"))
    committed = json.loads((DEMO_DICTIONARY / "index.json").read_text(encoding="utf-8"))
    assert ours == committed
    assert json.loads((out / "skeleton.json").read_text()) == json.loads(
        (DEMO_DICTIONARY / "skeleton.json").read_text())
    assert sorted(p.name for p in (out / "clips").iterdir()) == sorted(
        p.name for p in (DEMO_DICTIONARY / "clips").iterdir())
    for entry in committed["entries"]:
        with np.load(out / entry["clip"]) as a, np.load(DEMO_DICTIONARY / entry["clip"]) as b:
            assert a.files == b.files
            assert list(a["roles"]) == list(b["roles"])
            for key in ("rotations", "face"):  # quantised: allow one step for float noise across machines
                assert np.abs(a[key].astype(int) - b[key].astype(int)).max() <= 1, (entry["gloss"], key)
            assert np.abs(a["hips"] - b["hips"]).max() < 1e-6


def test_every_shared_example_plans_on_the_demo(shared_dir: Path, demo) -> None:
    from converter.pipeline import PlanOptions, check

    for f in sorted((shared_dir / "mms-examples").glob("*.csv")):
        result = check(f, demo, PlanOptions())
        unknown = [e.to_dict() for e in result.errors if e.code == "unknown-gloss"]
        assert unknown == [], f.name
