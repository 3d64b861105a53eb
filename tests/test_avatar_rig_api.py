"""A user's avatar through the API: the page sends the avatar's glTF JSON as the part `rig`; the answer
is the animation retargeted onto that skeleton, with channels named after its nodes."""

from __future__ import annotations

import io
import json

import numpy as np
import pytest

from converter.importers.gltf_clips import clips_from_gltf
from server import close_app, create_app
from tests.gltf_build import build_humanoid, glb_bytes, mixamo_name
from tests.gltf_validator import problems, validate

MMS = b"maingloss,duration,transition\nINDEX,0.6,0.2\nNICHT,0.6,0.2\n"


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    app = create_app({"work_dir": str(tmp_path_factory.mktemp("video"))})
    yield app.test_client()
    close_app(app)


def _rig_json(doc) -> bytes:
    """What the page sends: the avatar's glTF JSON without buffers."""
    data = json.loads(doc.to_json())
    data.pop("buffers", None)
    return json.dumps(data).encode()


def _post(client, rig: bytes | None, route: str = "/api/realize?format=glb"):
    form = {"file": (io.BytesIO(MMS), "s.mms.csv")}
    if rig is not None:
        form["rig"] = (io.BytesIO(rig), "rig.json", "application/json")
    return client.post(route, data=form, content_type="multipart/form-data")


def _directions(glb: bytes, tmp_path, name: str, a: str, b: str, names: dict) -> np.ndarray:
    """World direction from joint role a to role b per frame, as the GLB poses its skeleton."""
    f = tmp_path / f"{name}.glb"
    f.write_bytes(glb)
    assert problems(validate(f)) == [], name
    (clip,) = clips_from_gltf(f)
    _, p = clip.motion.world()
    sk = clip.motion.skeleton
    v = p[:, sk.index(names[b])] - p[:, sk.index(names[a])]
    return v / np.linalg.norm(v, axis=1, keepdims=True)


AVATAR_NAMES = {"rightLowerArm": "lowerarm_r", "rightHand": "hand_r", "leftLowerArm": "lowerarm_l",
                "leftHand": "hand_l"}


@pytest.mark.parametrize("kind", ["vrm", "mixamo"])
def test_animation_on_a_users_avatar_points_the_bones_where_ours_do(client, tmp_path, kind):
    if kind == "vrm":  # VRM 1.0, roles declared, no fingers, rests turned
        doc = build_humanoid(fingers=False, mesh=True, rest_seed=3, extension="VRMC_vrm")
        names = {r: r for r in AVATAR_NAMES}
    else:  # Mixamo names, detected; armature node scaled 0.01
        doc = build_humanoid(mixamo_name, root_scale=0.01, mesh=True)
        names = {r: mixamo_name(r) for r in AVATAR_NAMES}
    resp = _post(client, _rig_json(doc))
    assert resp.status_code == 200, resp.get_json()
    info = json.loads(resp.headers["X-MMS-Avatar"])
    assert info["rig"] == ("VRMC_vrm" if kind == "vrm" else "mixamo")
    if kind == "vrm":
        assert any("no right finger bones" in w for w in info["warnings"])
    else:
        assert not [w for w in info["warnings"] if "finger" in w]
    theirs = _directions(resp.data, tmp_path, kind, "rightLowerArm", "rightHand", names)
    default = _post(client, None)
    ours = _directions(default.data, tmp_path, "default", "rightLowerArm", "rightHand", AVATAR_NAMES)
    assert len(theirs) == len(ours)
    angle = np.degrees(np.arccos(np.clip(np.sum(theirs * ours, axis=1), -1, 1)))
    assert angle.max() < 1.0, angle.max()  # retargeting keeps each bone's direction
    moving = np.degrees(np.arccos(np.clip(ours @ ours[0], -1, 1))).max()
    assert moving > 10  # and the forearm does move


def test_sign_preview_on_a_users_avatar(client, tmp_path):
    doc = build_humanoid(mesh=True, extension="VRMC_vrm")
    form = {"rig": (io.BytesIO(_rig_json(doc)), "rig.json", "application/json")}
    resp = client.post("/api/dictionary/INDEX?format=glb", data=form, content_type="multipart/form-data")
    assert resp.status_code == 200, resp.get_json()
    f = tmp_path / "sign.glb"
    f.write_bytes(resp.data)
    assert problems(validate(f)) == []
    targets = {n["name"] for n in json.loads(resp.data[20:20 + int.from_bytes(resp.data[12:16], "little")])
               ["nodes"]}
    assert {"rightHand", "hips", "head"} <= targets


@pytest.mark.parametrize(("rig", "message"), [
    (b"{not json", "not JSON"),
    (b'{"asset": {"version": "2.0"}}', "not a glTF document with nodes"),
    (json.dumps({"asset": {"version": "2.0"}, "nodes": [
        {"name": "a", "children": [1]}, {"name": "b", "children": [2]}, {"name": "c"}]}).encode(),
     "not recognised"),
    (json.dumps({"asset": {"version": "2.0"}, "nodes": [{"name": "a", "children": [7]}]}).encode(), "bad"),
])
def test_bad_avatar_rig_is_a_400_naming_the_field(client, rig, message):
    resp = _post(client, rig)
    assert resp.status_code == 400
    (err,) = resp.get_json()["errors"]
    assert err["code"] == "bad-avatar" and err["field"] == "rig" and message in err["message"], err


def test_whole_glb_json_chunk_is_accepted(client):
    """The page may send the GLB's JSON chunk as it is (buffers and meshes included)."""
    data = glb_bytes(build_humanoid(mesh=True, extension="VRMC_vrm"))
    length = int.from_bytes(data[12:16], "little")
    resp = _post(client, data[20:20 + length])
    assert resp.status_code == 200, resp.get_json()
