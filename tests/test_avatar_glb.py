"""The committed default avatar GLB: valid glTF, the contract's structure, skin and morph-target rules."""

from __future__ import annotations

import numpy as np
import pytest
from gltf_validator import validate

from converter.avatar import avatar_path, load_avatar_skeleton
from converter.face import ARKIT_BLENDSHAPES
from converter.gltf import Document, read_accessor, read_gltf

MAX_BYTES = 8 * 1024 * 1024


@pytest.fixture(scope="module")
def gltf() -> Document:
    return read_gltf(avatar_path())


def read(gltf: Document, index: int) -> np.ndarray:
    """Dense accessor data (sparse applied; no bufferView = zeros)."""
    return read_accessor(gltf, index)


def test_validator_reports_no_errors_or_warnings():
    report = validate(avatar_path())
    issues = report["issues"]
    assert issues["numErrors"] == 0 and issues["numWarnings"] == 0, issues["messages"][:10]
    assert report["info"]["hasSkins"] and report["info"]["hasMorphTargets"]
    assert report["info"]["maxInfluences"] <= 4


def test_size_limit():
    assert avatar_path().stat().st_size <= MAX_BYTES


def test_joint_nodes_are_the_skeleton(gltf):
    skel = load_avatar_skeleton()
    js = gltf.json
    joints = js["skins"][0]["joints"]
    assert [js["nodes"][j]["name"] for j in joints] == list(skel.names)
    for j, node_index in enumerate(joints):
        node = js["nodes"][node_index]
        assert node.get("rotation") in (None, [0.0, 0.0, 0.0, 1.0])
        np.testing.assert_allclose(node.get("translation") or [0, 0, 0], skel.offsets[j], atol=1e-7)
        children = sorted(joints.index(c) for c in (node.get("children") or []))
        assert children == sorted(int(c) for c in skel.children(j))
    # Inverse bind matrices undo the rest world transform (identity rotation, translation = world position).
    ibm = read(gltf, js["skins"][0]["inverseBindMatrices"]).reshape(-1, 4, 4).transpose(0, 2, 1)
    _, world = skel.rest_world()
    np.testing.assert_allclose(ibm[:, :3, :3], np.tile(np.eye(3), (len(joints), 1, 1)), atol=1e-7)
    np.testing.assert_allclose(ibm[:, :3, 3], -world, atol=1e-6)


def test_body_node_carries_the_52_arkit_targets_sparse(gltf):
    js = gltf.json
    body = [n for n in js["nodes"] if n["name"] == "Body"]
    assert len(body) == 1 and body[0].get("mesh") is not None and body[0].get("skin") == 0
    mesh = js["meshes"][body[0]["mesh"]]
    assert mesh["extras"]["targetNames"] == list(ARKIT_BLENDSHAPES)
    assert mesh["weights"] == [0.0] * 52
    for prim in mesh["primitives"]:
        assert len(prim["targets"]) == 52
        for target in prim["targets"]:
            acc = js["accessors"][target["POSITION"]]
            assert acc.get("bufferView") is None  # sparse (or all zeros), never a dense copy
    skin = mesh["primitives"][0]
    jaw = read(gltf, skin["targets"][ARKIT_BLENDSHAPES.index("jawOpen")]["POSITION"])
    blink = read(gltf, skin["targets"][ARKIT_BLENDSHAPES.index("eyeBlinkLeft")]["POSITION"])
    pos = read(gltf, skin["attributes"]["POSITION"])
    # jawOpen moves the chin down; eyeBlinkLeft moves the signer's left (+X) upper lid down, near the eyes.
    moved = np.linalg.norm(jaw, axis=1) > 1e-3
    assert moved.sum() > 100 and jaw[moved, 1].mean() < 0
    amount = np.linalg.norm(blink, axis=1)
    centre = (pos * amount[:, None]).sum(axis=0) / amount.sum()
    assert (amount > 1e-3).sum() > 20 and centre[0] > 0.015 and 1.5 < centre[1] < 1.65
    assert blink[amount > 0.5 * amount.max(), 1].mean() < 0  # the lid comes down


def test_skin_weights_at_most_four_normalised(gltf):
    for mesh in gltf.json["meshes"]:
        for prim in mesh["primitives"]:
            joints = read(gltf, prim["attributes"]["JOINTS_0"])
            weights = read(gltf, prim["attributes"]["WEIGHTS_0"])
            np.testing.assert_allclose(weights.sum(axis=1), 1.0, atol=2e-7)
            assert np.all(weights >= 0)
            assert np.all(joints[weights == 0] == 0)
            assert joints.max() < len(gltf.json["skins"][0]["joints"])


def test_feet_on_the_ground_and_signer_faces_plus_z(gltf):
    skel = load_avatar_skeleton()
    _, world = skel.rest_world()
    position = [gltf.json["accessors"][p["attributes"]["POSITION"]] for m in gltf.json["meshes"]
                for p in m["primitives"]]
    lo = np.min([a["min"] for a in position], axis=0)
    hi = np.max([a["max"] for a in position], axis=0)
    assert abs(lo[1]) < 0.01 and 1.6 < hi[1] < 1.9  # metres, standing on y = 0
    nose_side = world[skel.index("head")][2]
    assert hi[2] - nose_side > 0.08  # the face is on the +Z side of the head joint
    assert world[skel.index("hand_l")][0] > 0  # the signer's left is +X


def test_credits_and_licence_in_asset(gltf):
    asset = gltf.json["asset"]
    text = (asset.get("copyright") or "") + str(asset.get("extras"))
    for needle in ("CC0", "MakeHuman", "MPFB2", "Mika Suominen", "Face Units"):
        assert needle in text
    assert asset["extras"]["license"] == "CC0-1.0"
