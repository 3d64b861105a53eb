"""Upstream's animation JSON is Blender's pose-bone rotation: relative to the bone's rest, in the bone's
own axes (`basis = R^-1 * B * R`), on upstream's rig, in its bone order.

Upstream's JSON is rebuilt here from its own BVH output (cases/<case>.bvh: B per bone, Blender axes)
and the reference rig's rest orientations (rig.json), independently of converter/rigs, and compared
with ours row by row at the same phase of each row."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from converter.bvh import read_bvh
from converter.dictionary import load_dictionary
from converter.motion import Motion
from converter.pipeline import check
from converter.realize import realize, row_frames
from converter.rigs import Rig, pose_basis, rig_for, upstream_rig
from converter.timeline.planner import PlanOptions
from converter.writers import write_motion, write_upstream_json

# Cases whose realisation is upstream's within a degree: the uninflected runs, and the inflected cases
# that do not move the hands (hand inflections are solved by another IK than upstream's: compared in
# tests/test_realize_reference.py by wrist position).
UNINFLECTED = ("Duration-INDEX-X6", "HandReloc-INDEX-X9")
INFLECTED = ("Duration-INDEX-X6", "Hold-INDEX-X6", "probe-AbsTiming-INDEX-NICHT")


@pytest.fixture(scope="module")
def ref(shared_dir) -> Path:
    return shared_dir / "reference" / "upstream"


@pytest.fixture(scope="module")
def dictionary(ref):
    return load_dictionary(ref / "dictionary")


def _json_quats(doc: dict) -> np.ndarray:
    """(T, B, 4) xyzw from the JSON's strings."""
    wxyz = np.array([[[float(v) for v in b["boneRotation"]] for b in f["rotationsDatas"]]
                     for f in doc["animData"]])
    return wxyz[..., [1, 2, 3, 0]]


def _at(q: np.ndarray, frames: np.ndarray) -> np.ndarray:
    """Quaternions (T, B, 4) slerped at fractional frames."""
    from converter.quat import slerp

    k = np.clip(np.floor(frames).astype(int), 0, len(q) - 2)
    return slerp(q[k], q[k + 1], (frames - k)[:, None])


def _upstream_basis(ref: Path, bvh: Path) -> tuple[list[str], np.ndarray]:
    """Upstream's JSON rebuilt from its BVH: Blender-axes local rotations B, basis = R^-1 B R."""
    bones = json.loads((ref / "rig.json").read_text())["bones"]
    names = [b["name"] for b in bones]
    R = Rotation.from_quat([[q[1], q[2], q[3], q[0]] for q in (b["rest_quat_wxyz"] for b in bones)])
    clip = read_bvh(bvh)
    C = Rotation.from_matrix(clip.format.axis_matrix)  # Blender -> glTF; ours = C B C^-1
    T = clip.motion.frames
    local = clip.motion.rotations[:, [clip.skeleton.index(n) for n in names]].reshape(-1, 4)
    B = C.inv() * Rotation.from_quat(local) * C
    Rt = Rotation.from_quat(np.tile(R.as_quat(), (T, 1)))
    return names, (Rt.inv() * B * Rt).as_quat().reshape(T, len(names), 4)


def _per_bone_medians(ref: Path, dictionary, case: str, inflected: bool) -> tuple[np.ndarray, list[str]]:
    timeline = json.loads((ref / "cases" / f"{case}.timeline.json").read_text())
    mode = "relative" if "--use-relative-time" in timeline["flags"] else "absolute"
    result = check(ref / "cases" / f"{case}.mms.csv", dictionary,
                   PlanOptions(mode=mode, without_inflection=not inflected))
    assert result.ok, [str(e) for e in result.errors]
    motion = realize(result.plan, dictionary).motion
    doc = json.loads(write_motion(motion, "json", rig=rig_for(dictionary.skeleton)))
    names, theirs = _upstream_basis(ref, ref / "cases" / f"{case}{'' if inflected else '.noinfl'}.bvh")
    assert doc["bones"] == names  # upstream's bones, in upstream's order
    ours = _json_quats(doc)
    first = int(timeline["action_frame_range"][0])
    errors = []
    for planned, row in zip(result.plan.rows, timeline["rows"], strict=True):
        a, b = int(row["start_frame"]), int(row["end_frame"])
        o0, o1 = row_frames(planned, motion.fps)
        assert abs(o0 - (a - 1)) <= 1 and abs(o1 - (b - 1)) <= 1  # rows within one frame
        u = np.linspace(0, 1, b - a + 1)  # the same phase of the row in both (ours may be a frame longer)
        mine = _at(ours, o0 + u * (o1 - o0))
        upstream = theirs[np.arange(a, b + 1) - first]
        diff = Rotation.from_quat(mine.reshape(-1, 4)).inv() * Rotation.from_quat(upstream.reshape(-1, 4))
        errors.append(np.degrees(diff.magnitude()).reshape(len(u), len(names)))
    return np.median(np.concatenate(errors), axis=0), names


CASES = [(c, False) for c in UNINFLECTED] + [(c, True) for c in INFLECTED]


@pytest.mark.parametrize(("case", "inflected"), CASES)
def test_json_is_upstreams_convention_on_the_reference_cases(ref, dictionary, case, inflected):
    medians, names = _per_bone_medians(ref, dictionary, case, inflected)
    worst = int(np.argmax(medians))
    assert medians.max() <= 1.0, f"{case}: {names[worst]} differs by {medians[worst]:.2f} deg (median)"


def test_the_old_world_aligned_rotations_are_not_upstreams(ref, dictionary):
    """The convention matters: the motion's own local rotations differ from upstream's by far more."""
    names, theirs = _upstream_basis(ref, ref / "cases" / "HandReloc-INDEX-X9.bvh")
    clip = read_bvh(ref / "cases" / "HandReloc-INDEX-X9.bvh")
    world_aligned = clip.motion.rotations[:, [clip.skeleton.index(n) for n in names]]
    err = (Rotation.from_quat(world_aligned.reshape(-1, 4)).inv()
           * Rotation.from_quat(theirs.reshape(-1, 4))).magnitude()
    assert np.degrees(err).max() > 60


def test_committed_rig_is_the_reference_rig(ref):
    """converter/rigs/profiles/upstream-avasag.rig.json carries rig.json's bones, order and rests."""
    data = json.loads((ref / "rig.json").read_text())
    rig = upstream_rig()
    assert list(rig.names) == [b["name"] for b in data["bones"]]
    theirs = np.array([[q[1], q[2], q[3], q[0]] for q in (b["rest_quat_wxyz"] for b in data["bones"])])
    assert np.abs(np.abs(np.sum(rig.rest * theirs, axis=1)) - 1).max() < 1e-6
    np.testing.assert_allclose(rig.heads, [b["head"] for b in data["bones"]], atol=1e-7)


def test_rest_pose_is_identity_and_json_decodes_back_to_the_pose():
    rig = upstream_rig()
    sk = rig.skeleton()
    rest = Motion.rest(sk, frames=2)
    np.testing.assert_allclose(np.abs(pose_basis(rest, rig)[..., 3]), 1.0, atol=1e-9)
    # a random pose: B = R basis R^-1 recomposes the world-aligned local rotations
    rot = Rotation.random(2 * sk.joint_count, random_state=3).as_quat().reshape(2, sk.joint_count, 4)
    m = rest.with_(rotations=rot)
    doc = write_upstream_json(m, rig)
    basis = _json_quats(doc)
    R = Rotation.from_quat(np.tile(rig.bone_axes(), (2, 1)))
    back = (R * Rotation.from_quat(basis.reshape(-1, 4)) * R.inv()).as_quat().reshape(rot.shape)
    err = Rotation.from_quat(back.reshape(-1, 4)).inv() * Rotation.from_quat(rot.reshape(-1, 4))
    assert np.degrees(err.magnitude()).max() < 1e-4


def test_json_on_another_rig_is_retargeted_onto_upstreams():
    """The demo dictionary (the avatar's rig): the JSON is still on upstream's bones, in its order."""
    demo = load_dictionary()
    result = check(b"maingloss,duration,transition\nINDEX,0.8,0.2\n", demo, PlanOptions(mode="relative"))
    motion = realize(result.plan, demo).motion
    assert rig_for(demo.skeleton) is None
    doc = json.loads(write_motion(motion, "json"))
    assert doc["bones"] == list(upstream_rig().names)
    assert len(doc["animData"]) == motion.frames
    q = _json_quats(doc)
    assert np.isfinite(q).all() and np.abs(np.linalg.norm(q, axis=-1) - 1).max() < 1e-5
    hand = doc["bones"].index("Bone_R_Hand")
    assert np.degrees(2 * np.arccos(np.clip(np.abs(q[:, hand, 3]), 0, 1))).max() > 10  # it moves


def test_rig_file_errors_name_the_file_and_field(tmp_path):
    from converter.rigs import RigProfileError, load_rig

    bad = tmp_path / "bad.rig.json"
    bad.write_text(json.dumps({"bones": [{"name": "a", "head": [0, 0, 0], "rest_quat_wxyz": [2, 0, 0, 0]}]}))
    with pytest.raises(RigProfileError, match=r"bad\.rig\.json: bones\[0\]: rest_quat_wxyz"):
        load_rig(bad)
    bad.write_text("{")
    with pytest.raises(RigProfileError, match="not a JSON rig file"):
        load_rig(bad)
    two_roots = {"bones": [{"name": "a", "head": [0, 0, 0], "rest_quat_wxyz": [1, 0, 0, 0]},
                           {"name": "b", "head": [0, 0, 1], "rest_quat_wxyz": [1, 0, 0, 0]}]}
    with pytest.raises(RigProfileError, match="one root"):
        Rig.from_dict(two_roots, where="x")
