"""GLB/glTF writer: structure, compactness, validity (Khronos validator), round trip of the values."""

import json

import numpy as np
from gltf_validator import problems, validate
from scipy.spatial.transform import Rotation
from test_realize_support import synthetic_dictionary, two_rows

from converter.avatar import avatar_path
from converter.gltf import read_accessor, read_glb
from converter.realize import realize
from converter.writers import write_motion
from converter.writers.glb import continuous_quats, write_glb

D = synthetic_dictionary()
MOTION = realize(two_rows(), D).motion


def _doc(data):
    doc = read_glb(data)
    return doc.json, doc.buffers[0]


def test_animation_targets_joint_nodes_by_name_and_body_weights(tmp_path):
    doc, blob = _doc(write_glb(MOTION, D.skeleton))
    anim = doc["animations"][0]
    assert anim["name"] == "mms"
    names = [doc["nodes"][c["target"]["node"]]["name"] for c in anim["channels"]]
    paths = {c["target"]["path"] for c in anim["channels"]}
    assert {"rotation", "translation", "weights"} <= paths
    assert "Body" in names and "hand_r" in names
    # still joints (the legs in these clips) get no channel
    assert "calf_l" not in names
    extras = anim["extras"]
    assert extras["fps"] == 60 and abs(extras["duration"] - MOTION.duration) < 1e-9
    assert [r["row"] for r in extras["rows"]] == [1, 2]


def test_rotations_survive_quantisation(tmp_path):
    path = tmp_path / "a.glb"
    path.write_bytes(write_glb(MOTION, D.skeleton))
    g = read_glb(path.read_bytes())
    anim = g.json["animations"][0]
    hand = [i for i, n in enumerate(g.json["nodes"]) if n["name"] == "hand_r"][0]
    ch = [c for c in anim["channels"] if c["target"] == {"node": hand, "path": "rotation"}][0]
    raw = read_accessor(g, anim["samplers"][ch["sampler"]]["output"])
    assert raw.dtype == np.int16
    q = raw.reshape(-1, 4) / 32767.0
    want = MOTION.rotations[:, D.skeleton.index("hand_r")]
    err = (Rotation.from_quat(q).inv() * Rotation.from_quat(want)).magnitude()
    assert err.max() < 1e-3


def test_validator_reports_no_errors_or_warnings(tmp_path):
    for name, data in (("anim.glb", write_glb(MOTION, D.skeleton)),
                       ("anim.gltf", write_motion(MOTION, "gltf", avatar_skeleton=D.skeleton))):
        path = tmp_path / name
        path.write_bytes(data)
        report = validate(path)
        assert problems(report) == [], (name, problems(report))


def test_embedded_avatar_is_self_contained_and_valid(tmp_path):
    path = tmp_path / "full.glb"
    path.write_bytes(write_motion(MOTION, "glb", avatar_skeleton=D.skeleton, embed_avatar=avatar_path()))
    doc, _ = _doc(path.read_bytes())
    assert any("skin" in n for n in doc["nodes"]) and doc["animations"][0]["name"] == "mms"
    report = validate(path)
    assert problems(report) == [], problems(report)


def test_sign_continuity_of_quaternions():
    q = Rotation.random(50, random_state=0).as_quat()[:, None]
    q[1::2] *= -1
    c = continuous_quats(q)
    assert np.all(np.sum(c[1:] * c[:-1], -1) >= 0)
    assert np.allclose(np.abs(c), np.abs(q))


def test_upstream_json_shape():
    """On upstream's rig (the avatar's motion is retargeted onto it); quaternions as strings
    (its convention is checked against upstream's output in tests/test_upstream_json.py)."""
    from converter.rigs import upstream_rig

    data = json.loads(write_motion(MOTION, "json"))
    assert data["bones"] == list(upstream_rig().names)
    assert abs(float(data["samplingRate"]) - 1 / 60) < 1e-12
    assert len(data["animData"]) == MOTION.frames
    first = data["animData"][0]["rotationsDatas"]
    assert len(first) == len(data["bones"])
    assert isinstance(first[0]["boneRotation"][0], str)
    w, x, y, z = (float(v) for v in first[data["bones"].index("Bone_R_Hand")]["boneRotation"])
    assert abs(w * w + x * x + y * y + z * z - 1) < 1e-5


def test_unknown_format_is_a_clear_error():
    import pytest

    with pytest.raises(ValueError, match="unknown output format"):
        write_motion(MOTION, "fbx")


def test_bvh_output_reads_back_with_the_same_frames():
    from converter.bvh import read_bvh

    text = write_motion(MOTION, "bvh", avatar_skeleton=D.skeleton).decode()
    clip = read_bvh(text)
    assert clip.motion.frames == MOTION.frames and abs(clip.motion.fps - 60) < 1e-6
    _, p0 = MOTION.world()
    _, p1 = clip.motion.world()
    j = D.skeleton.index("hand_r")
    k = clip.skeleton.index("hand_r")
    assert np.abs(p0[:, j] - p1[:, k]).max() < 1e-3


def test_motion_on_a_bvh_rig_reaches_the_avatar_and_validates(shared_dir, tmp_path):
    from converter.avatar import load_avatar_skeleton
    from converter.dictionary import load_dictionary
    from converter.pipeline import check

    ref = shared_dir / "reference" / "upstream"
    d = load_dictionary(ref / "dictionary")
    result = check(ref / "cases" / "HandReloc-INDEX-X9.mms.csv", d)
    motion = realize(result.plan, d).motion
    avatar = load_avatar_skeleton()
    path = tmp_path / "ref.glb"
    path.write_bytes(write_motion(motion, "glb", avatar_skeleton=avatar))
    doc = read_glb(path.read_bytes()).json
    names = {doc["nodes"][c["target"]["node"]]["name"] for c in doc["animations"][0]["channels"]}
    assert {"hand_r", "upperarm_r", "spine_03"} <= names
    assert doc["animations"][0]["extras"]["rows"][0]["gloss"] == "INDEX"
    assert problems(validate(path)) == []
