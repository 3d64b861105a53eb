"""Our dictionary folder format: round trip, lazy clips, gloss text never reaching a file, clear errors."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from converter.dictionary import Dictionary, DictionaryError, load_dictionary
from converter.dictionary.store import ClipRecord, clip_filename, write_dictionary
from converter.gloss import GlossRef
from converter.motion import Motion
from converter.skeleton import Skeleton

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def skeleton() -> Skeleton:
    return Skeleton.load(ROOT / "assets" / "avatar" / "skeleton.json")


def _motion(sk: Skeleton, frames: int = 12, seed: int = 0) -> Motion:
    rng = np.random.default_rng(seed)
    rot = sk.rest_pose(frames)
    for role in ("rightUpperArm", "rightLowerArm", "rightIndexProximal", "head"):
        rot[:, sk.role_index(role)] = Rotation.from_rotvec(rng.normal(0, 0.4, (frames, 3))).as_quat()
    root = sk.offsets[0] + rng.normal(0, 0.01, (frames, 3))
    face = rng.uniform(0, 1, (frames, 52))
    return Motion(skeleton=sk, fps=60.0, rotations=rot, root_translation=root, face=face)


def _write(folder: Path, sk: Skeleton, glosses: list[GlossRef]) -> dict[GlossRef, Motion]:
    clips = {g: _motion(sk, 10 + k, seed=k) for k, g in enumerate(glosses)}
    meta = {"name": "t", "licence": "CC0", "synthetic": True, "notes": "test"}
    write_dictionary(folder, sk, [ClipRecord(g, m, source="test") for g, m in clips.items()], meta)
    return clips


def test_round_trip_keeps_motion_within_quantisation(tmp_path: Path, skeleton: Skeleton) -> None:
    glosses = [GlossRef("fa", "A"), GlossRef("signs", "INDEX"), GlossRef("num", "5")]
    clips = _write(tmp_path, skeleton, glosses)
    d = load_dictionary(tmp_path)
    assert isinstance(d, Dictionary)
    assert set(d.glosses()) == set(glosses)
    assert d.meta["synthetic"] is True and d.meta["licence"] == "CC0"
    for g, m in clips.items():
        back = d.clip(g)
        assert back.frames == m.frames == d.nominal(g).frames
        dots = np.abs(np.sum(back.rotations * m.rotations, axis=-1))
        assert np.degrees(2 * np.arccos(np.clip(dots, 0, 1))).max() < 0.01
        assert np.abs(back.root_translation - m.root_translation).max() < 1e-6
        assert np.abs(back.face - m.face).max() <= 0.5 / 255 + 1e-9
        _, p0 = m.world()
        _, p1 = back.world()
        assert np.abs(p0 - p1).max() < 1e-4


def test_clips_load_lazily(tmp_path: Path, skeleton: Skeleton) -> None:
    _write(tmp_path, skeleton, [GlossRef("fa", "A"), GlossRef("fa", "B")])
    d = load_dictionary(tmp_path)
    for f in (tmp_path / "clips").glob("*.npz"):
        f.unlink()  # the index alone must be enough to load and plan
    assert d.nominal(GlossRef("fa", "A")).frames == 10
    with pytest.raises(DictionaryError, match="clip file not found"):
        d.clip(GlossRef("fa", "A"))


def test_file_names_never_carry_raw_gloss_text(tmp_path: Path, skeleton: Skeleton) -> None:
    evil = [GlossRef("signs", "../../etc/passwd"), GlossRef("signs", "..\\..\\x"), GlossRef("a/b", "c:d"),
            GlossRef("signs", "HAUS"), GlossRef("signs", "haus")]
    _write(tmp_path, skeleton, evil)
    names = sorted(p.name for p in (tmp_path / "clips").iterdir())
    assert len(names) == len(evil)  # case and punctuation variants never collide
    assert all("/" not in n and "\\" not in n and ".." not in n for n in names)
    assert [p for p in tmp_path.rglob("*") if p.is_file() and tmp_path not in p.resolve().parents] == []
    d = load_dictionary(tmp_path)
    assert d.clip(evil[0]).frames == 10  # a weird gloss is fine as data
    assert clip_filename(evil[0]) != clip_filename(evil[1])


def test_gloss_lookups_go_through_the_index_only(tmp_path: Path, skeleton: Skeleton) -> None:
    _write(tmp_path, skeleton, [GlossRef("fa", "A")])
    (tmp_path / "secret.npz").write_bytes((tmp_path / "clips").joinpath(clip_filename(GlossRef("fa", "A")))
                                          .read_bytes())
    d = load_dictionary(tmp_path)
    for text in ("../secret", "../../etc/passwd", "clips/fa_A", "/etc/passwd", "fa:../secret"):
        g = GlossRef.parse(text)
        assert g not in d and d.nominal(g) is None
        with pytest.raises(KeyError):
            d.clip(g)


@pytest.mark.parametrize("clip", ["../secret.npz", "clips/../../x.npz", "/etc/passwd", "clips/a b.npz",
                                  "clips/x.bvh", 5])
def test_index_cannot_point_outside_clips(tmp_path: Path, skeleton: Skeleton, clip) -> None:
    _write(tmp_path, skeleton, [GlossRef("fa", "A")])
    index = json.loads((tmp_path / "index.json").read_text())
    index["entries"][0]["clip"] = clip
    (tmp_path / "index.json").write_text(json.dumps(index))
    with pytest.raises(DictionaryError, match=r"entries\[0\]"):
        load_dictionary(tmp_path)


def test_bad_folders_give_clear_errors(tmp_path: Path, skeleton: Skeleton) -> None:
    with pytest.raises(DictionaryError, match="no such dictionary folder"):
        load_dictionary(tmp_path / "missing")
    (tmp_path / "file.txt").write_text("x")
    with pytest.raises(DictionaryError, match="not a file"):
        load_dictionary(tmp_path / "file.txt")
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(DictionaryError, match="no index.json and no BVH files"):
        load_dictionary(empty)
    garbled = tmp_path / "garbled"
    garbled.mkdir()
    (garbled / "index.json").write_text("{not json")
    with pytest.raises(DictionaryError, match="not valid JSON"):
        load_dictionary(garbled)
    (garbled / "index.json").write_text(json.dumps({"format": "something-else"}))
    with pytest.raises(DictionaryError, match="not an mms-player-dictionary index"):
        load_dictionary(garbled)
    ok = tmp_path / "ok"
    _write(ok, skeleton, [GlossRef("fa", "A")])
    (ok / "skeleton.json").write_text("[]")
    with pytest.raises(DictionaryError, match="skeleton.json"):
        load_dictionary(ok)


def test_garbled_clip_file_is_a_clear_error(tmp_path: Path, skeleton: Skeleton) -> None:
    _write(tmp_path, skeleton, [GlossRef("fa", "A")])
    (tmp_path / "clips" / clip_filename(GlossRef("fa", "A"))).write_bytes(b"garbage")
    d = load_dictionary(tmp_path)
    with pytest.raises(DictionaryError, match="not a readable clip"):
        d.clip(GlossRef("fa", "A"))


def test_duplicate_glosses_are_rejected(tmp_path: Path, skeleton: Skeleton) -> None:
    _write(tmp_path, skeleton, [GlossRef("fa", "A")])
    index = json.loads((tmp_path / "index.json").read_text())
    index["entries"].append(dict(index["entries"][0]))
    (tmp_path / "index.json").write_text(json.dumps(index))
    with pytest.raises(DictionaryError, match="listed twice"):
        load_dictionary(tmp_path)


def test_a_gloss_is_known_by_its_trimmed_name(tmp_path: Path, skeleton: Skeleton) -> None:
    # An MMS cell is read trimmed: an index id " A " (the HamNoSys corpus has " UNSICHER") must be "A".
    _write(tmp_path, skeleton, [GlossRef("fa", "A")])
    index = json.loads((tmp_path / "index.json").read_text())
    index["entries"][0]["id"] = " A "
    (tmp_path / "index.json").write_text(json.dumps(index))
    assert GlossRef("fa", "A") in load_dictionary(tmp_path)
    index["entries"].append({**index["entries"][0], "id": "A"})
    (tmp_path / "index.json").write_text(json.dumps(index))
    with pytest.raises(DictionaryError, match="listed twice"):
        load_dictionary(tmp_path)


def test_bvh_folder_goes_to_the_bvh_loader(tmp_path: Path, skeleton: Skeleton) -> None:
    from converter.bvh import write_bvh

    (tmp_path / "fa").mkdir()
    (tmp_path / "fa" / "A.bvh").write_text(write_bvh(_motion(skeleton, 8)))
    d = load_dictionary(tmp_path)
    assert d.glosses() == [GlossRef("fa", "A")]
    assert d.clip(GlossRef("fa", "A")).frames == 8


def test_round_trip_on_a_rig_with_non_identity_rests(tmp_path: Path, skeleton: Skeleton) -> None:
    rng = np.random.default_rng(3)
    rests = Rotation.from_rotvec(rng.normal(0, 0.5, (skeleton.joint_count, 3))).as_quat()
    tilted = Skeleton(skeleton.names, skeleton.parents, skeleton.offsets, rests, skeleton.roles, "tilted")
    m = _motion(tilted, 9)
    write_dictionary(tmp_path, tilted, [ClipRecord(GlossRef("fa", "A"), m)], {"name": "t"})
    back = load_dictionary(tmp_path).clip(GlossRef("fa", "A"))
    _, p0 = m.world()
    _, p1 = back.world()
    assert np.abs(p0 - p1).max() < 1e-4


def test_writer_never_overwrites_a_foreign_folder(tmp_path: Path, skeleton: Skeleton) -> None:
    (tmp_path / "photos").mkdir()
    (tmp_path / "photos" / "me.jpg").write_bytes(b"x")
    with pytest.raises(DictionaryError, match="not a dictionary folder"):
        _write(tmp_path / "photos", skeleton, [GlossRef("fa", "A")])
    assert (tmp_path / "photos" / "me.jpg").exists()
    _write(tmp_path / "d", skeleton, [GlossRef("fa", "A"), GlossRef("fa", "B")])
    _write(tmp_path / "d", skeleton, [GlossRef("fa", "C")])  # rewriting a dictionary replaces its clips
    assert [p.name for p in (tmp_path / "d" / "clips").iterdir()] == [clip_filename(GlossRef("fa", "C"))]
