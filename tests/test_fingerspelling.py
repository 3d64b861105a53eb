"""The recorded DGS finger alphabet (assets/dictionary/fingerspelling-gsg/): rebuilt from the wheel,
plausible, faithful to its landmarks, and what the upstream FingerAlphabet example now plays."""

from __future__ import annotations

import filecmp
import json
from pathlib import Path

import numpy as np
import pytest

from converter.dictionary import load_dictionaries, load_dictionary
from converter.dictionary.demo.checks import clip_problems
from converter.dictionary.fingerspelling import LEXICON, build_fingerspelling, letter_gloss, lexicon_rows
from converter.dictionary.load import FINGERSPELLING_GSG
from converter.gloss import GlossRef
from converter.pose.fidelity import (
    clip_fidelity,
    finger_angular_speed,
    handshape,
    handshape_distance,
    segment_reference,
)
from converter.pose.format import parse_pose

LETTERS = [*"ABCDEFGHIJKLMNOPQRSTUVWXYZ", "AUM", "OUM", "UUM", "SS"]
# Plausibility bound for finger joints after filtering: 30 rad/s (about 1700 deg/s), within the peak
# speeds of fast voluntary finger flexion in people (about 1000-2000 deg/s); 95 % of frame steps must
# stay under 15 rad/s (860 deg/s): a handshape change takes a tenth of a second or more.
FINGER_PEAK, FINGER_P95 = 30.0, 15.0


@pytest.fixture(scope="module")
def letters():
    return load_dictionary(FINGERSPELLING_GSG)


@pytest.fixture(scope="module")
def recordings(letters, spoken_to_signed_wheel):
    return {e.gloss: parse_pose(spoken_to_signed_wheel.read(e.source.file), e.source.file)
            for e in letters.entries()}


def test_thirty_recorded_letters_with_provenance(letters) -> None:
    assert sorted(str(g) for g in letters.glosses()) == sorted(f"fa:{x}" for x in LETTERS)
    index = json.loads((FINGERSPELLING_GSG / "index.json").read_text(encoding="utf-8"))
    assert index["synthetic"] is False and index["fps"] == 60.0
    for e in letters.entries():
        assert e.recorded and e.licence.startswith("MIT")
        assert e.source.package == "spoken-to-signed" and e.source.version == "0.4.0"
        assert e.source.file.startswith(LEXICON + "gsg/") and e.source.file.endswith(".pose")
        assert 0.5 <= e.duration <= 1.5


def test_letter_names_follow_the_upstream_dictionary() -> None:
    assert [str(letter_gloss(x)) for x in ("A", "ä", "Ö", "ü", "ß", "x")] == [
        "fa:A", "fa:AUM", "fa:OUM", "fa:UUM", "fa:SS", "fa:X"]


def test_build_reproduces_the_committed_letters(tmp_path: Path, spoken_to_signed_wheel) -> None:
    out = build_fingerspelling("gsg", tmp_path / "fs", wheel=spoken_to_signed_wheel.filename)
    assert (out / "index.json").read_bytes() == (FINGERSPELLING_GSG / "index.json").read_bytes()
    assert (out / "skeleton.json").read_bytes() == (FINGERSPELLING_GSG / "skeleton.json").read_bytes()
    names = sorted(p.name for p in (FINGERSPELLING_GSG / "clips").iterdir())
    assert names == sorted(p.name for p in (out / "clips").iterdir())
    same = [n for n in names
            if filecmp.cmp(out / "clips" / n, FINGERSPELLING_GSG / "clips" / n, shallow=False)]
    if len(same) < len(names):  # another CPU may round differently: then within a small angle
        built, committed = load_dictionary(out), load_dictionary(FINGERSPELLING_GSG)
        for g in committed.glosses():
            dot = np.abs(np.sum(built.clip(g).rotations * committed.clip(g).rotations, axis=-1))
            assert np.degrees(2 * np.arccos(np.clip(dot, 0, 1))).max() < 1.0, g


def test_every_other_language_is_listed(spoken_to_signed_wheel) -> None:
    rows = lexicon_rows(spoken_to_signed_wheel, "ase")
    assert len(rows) >= 26 and all(r["signed_language"] == "ase" for r in rows)
    with pytest.raises(ValueError, match="no fingerspelling lexicon for 'xxx'.*gsg"):
        lexicon_rows(spoken_to_signed_wheel, "xxx")


def test_letters_are_plausible(letters) -> None:
    speeds = []
    for e in letters.entries():
        clip = letters.clip(e.gloss)
        # joint ranges, wrist bend and forearm twist, elbow, hands outside the body (the demo's checks;
        # the demo's wrist-speed bound is for authored signs: recorded hands enter faster)
        found = [p for p in clip_problems(clip) if "wrist moves" not in p]
        assert found == [], (e.gloss, found)
        speeds.append(finger_angular_speed(clip).ravel())
    s = np.concatenate(speeds)
    assert s.max() < FINGER_PEAK and np.quantile(s, 0.95) < FINGER_P95


def test_handshapes_are_pairwise_distinct(letters) -> None:
    shapes = {e.gloss: handshape(letters.clip(e.gloss)) for e in letters.entries()}
    keys = list(shapes)
    dist = [(handshape_distance(shapes[a], shapes[b]), a, b)
            for i, a in enumerate(keys) for b in keys[i + 1:]]
    closest = min(dist)
    assert closest[0] > 3.0, closest  # U and UUM (U with a movement) are the closest pair


def test_letters_follow_their_landmarks(letters, recordings) -> None:
    ref = segment_reference(list(recordings.values()))
    hand, dirs, wrist = [], [], []
    for g, pose in recordings.items():
        f = clip_fidelity(letters.clip(g), pose, ref)
        hand.append(np.median(f.hand_error))
        dirs.append(f.direction_error)
        wrist.append(np.median(f.wrist_error))
    # exact figures: bench/bench_pose.py and docs/dictionary.md; these bounds catch a regression
    assert np.median(hand) <= 0.065 and max(hand) <= 0.14
    assert np.median(np.concatenate(dirs)) <= 6.0
    assert np.median(wrist) <= 0.05 and max(wrist) <= 0.1


def test_synthetic_letter_scores_worse_than_the_recorded_one(letters, recordings) -> None:
    """The measure tells letters apart: the demo's authored A, and recorded wrong letters, are further
    from the recorded A's landmarks than the recorded A is."""
    from converter.dictionary.load import DEMO_DICTIONARY

    ref = segment_reference(list(recordings.values()))
    pose = recordings[GlossRef("fa", "A")]
    score = {name: float(np.median(clip_fidelity(d.clip(GlossRef("fa", name)), pose, ref).hand_error))
             for name, d in (("A", letters), ("B", letters), ("L", letters))}
    demo_a = float(np.median(clip_fidelity(load_dictionary(DEMO_DICTIONARY).clip(GlossRef("fa", "A")),
                                           pose, ref).hand_error))
    assert score["A"] < demo_a and score["A"] < score["B"] and score["A"] < score["L"]


def test_finger_alphabet_example_plays_the_recorded_letters(shared_dir: Path) -> None:
    from converter.pipeline import check
    from converter.realize import realize

    d = load_dictionaries()
    result = check(shared_dir / "mms-examples" / "FingerAlphabet.mms.csv", d)
    assert result.ok
    played = {r.gloss for r in result.plan.rows if r.gloss is not None and r.gloss.cls == "fa"}
    assert {str(g) for g in played if d.entry(g).recorded} == {f"fa:{x}" for x in LETTERS}
    assert not d.entry(GlossRef("fa", "SCH")).recorded  # no recording: stays synthetic, labelled
    res = realize(result.plan, d)
    row = next(r for r in result.plan.rows if r.gloss == GlossRef("fa", "B"))
    t = 0.5 * (row.start + row.end)
    k = int(round(t * res.motion.fps))
    clip = d.clip(row.gloss)
    j = d.skeleton.role_index("rightIndexIntermediate")
    got = res.motion.rotations[k, j]
    near = np.abs(clip.rotations[:, j] @ got).max()  # the played finger pose is one of the clip's
    assert near > np.cos(np.radians(3) / 2)
