"""converter/gltf/passes/split_still.py: the triangles no morph target moves leave for a mesh without
targets, on a twin node with the same skin; every triangle keeps its vertex values."""

from __future__ import annotations

import numpy as np
from gltf_validator import problems, validate

from converter.gltf import ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER, Document, accessor_values, glb, read_glb
from converter.gltf.passes import split_still


def _grid(n: int) -> tuple[np.ndarray, np.ndarray]:
    """An n x n grid of vertices in the plane z = 0 and its 2 (n-1)^2 triangles."""
    y, x = np.mgrid[:n, :n]
    pos = np.stack([x.ravel(), y.ravel(), np.zeros(n * n)], axis=1).astype(np.float32)
    v = np.arange(n * n).reshape(n, n)
    a, b, c, d = v[:-1, :-1].ravel(), v[:-1, 1:].ravel(), v[1:, 1:].ravel(), v[1:, :-1].ravel()
    tris = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    return pos, tris.astype(np.uint16)


def _doc(n: int = 20, moved_rows: int = 4) -> tuple[Document, np.ndarray, np.ndarray, np.ndarray]:
    pos, tris = _grid(n)
    delta = np.zeros_like(pos)
    delta[pos[:, 1] < moved_rows, 2] = 0.01  # a target moves the first rows only (a "face")
    normal = np.zeros_like(pos)
    normal[(pos[:, 1] == moved_rows) & (pos[:, 0] == 3)] = [0.0, 0.1, 0.0]  # one more vertex, by its normal
    joints = np.zeros((len(pos), 4), np.uint8)
    weights = np.zeros((len(pos), 4), np.float32)
    weights[:, 0] = 1.0
    doc = Document()
    prim = {"attributes": {
        "POSITION": doc.accessor(pos, bounds=True, target=ARRAY_BUFFER),
        "NORMAL": doc.accessor(np.tile([0, 0, 1], (len(pos), 1)).astype(np.float32), target=ARRAY_BUFFER),
        "JOINTS_0": doc.accessor(joints, target=ARRAY_BUFFER),
        "WEIGHTS_0": doc.accessor(weights, target=ARRAY_BUFFER)},
        "indices": doc.accessor(tris.ravel(), target=ELEMENT_ARRAY_BUFFER), "material": 0,
        "targets": [{"POSITION": doc.accessor(delta, bounds=True), "NORMAL": doc.accessor(normal)},
                    {"POSITION": doc.accessor(np.zeros_like(pos), bounds=True)}]}
    ibm = doc.accessor(np.eye(4, dtype=np.float32).reshape(1, 16))
    doc.json.update(
        meshes=[{"name": "Body", "primitives": [prim], "weights": [0.0, 0.0],
                 "extras": {"targetNames": ["a", "b"]}}],
        materials=[{"name": "skin"}],
        nodes=[{"name": "joint"}, {"name": "Body", "mesh": 0, "skin": 0}],
        skins=[{"joints": [0], "inverseBindMatrices": ibm}], scenes=[{"nodes": [0, 1]}], scene=0)
    return doc, pos, tris, delta


def _triangles(doc: Document, prim: dict) -> np.ndarray:
    """(T, 3, 3) corner positions of a primitive."""
    tris = accessor_values(doc, prim["indices"]).astype(int).reshape(-1, 3)
    return accessor_values(doc, prim["attributes"]["POSITION"])[tris]


def test_unmoved_triangles_move_to_a_twin_node_without_targets(tmp_path):
    doc, pos, tris, delta = _doc()
    split_still(doc, min_vertices=10)
    path = tmp_path / "split.glb"
    path.write_bytes(glb(doc))
    assert problems(validate(path)) == []
    back = read_glb(path.read_bytes())
    js = back.json
    assert [m["name"] for m in js["meshes"]] == ["Body", "Body_still"]
    assert js["nodes"][2] == {"name": "Body_still", "skin": 0, "mesh": 1}
    assert js["scenes"][0]["nodes"] == [0, 1, 2]  # beside Body
    morphed, still = js["meshes"][0]["primitives"][0], js["meshes"][1]["primitives"][0]
    assert "targets" not in still and still["material"] == 0 and len(morphed["targets"]) == 2
    assert js["meshes"][0]["extras"] == {"targetNames": ["a", "b"]}
    moved = np.any(delta != 0, axis=1)
    moved[(pos[:, 1] == 4) & (pos[:, 0] == 3)] = True
    # every triangle is drawn once, by the mesh its corners call for
    a, b = _triangles(back, morphed), _triangles(back, still)
    assert len(a) + len(b) == len(tris)
    expect_still = pos[tris][~moved[tris].any(axis=1)]
    key = lambda t: sorted(map(tuple, t.reshape(len(t), -1).tolist()))  # noqa: E731
    assert key(b) == key(expect_still)
    assert key(np.concatenate([a, b])) == key(pos[tris])
    # the morphed mesh keeps only the vertices its triangles use, with their deltas
    n_morphed = back.json["accessors"][morphed["attributes"]["POSITION"]]["count"]
    assert n_morphed == len(np.unique(tris[moved[tris].any(axis=1)]))
    d = accessor_values(back, morphed["targets"][0]["POSITION"])
    p = accessor_values(back, morphed["attributes"]["POSITION"])
    np.testing.assert_array_equal(d[:, 2] != 0, p[:, 1] < 4)


def test_a_small_still_part_stays_and_meshes_without_targets_are_untouched():
    doc, *_ = _doc(n=6, moved_rows=4)  # 11 unmoved vertices (rows 4 and 5)
    split_still(doc, min_vertices=12)
    assert glb(doc) == glb(_doc(n=6, moved_rows=4)[0])
    doc, before = _doc()[0], _doc()[0]
    for d in (doc, before):
        d.json["meshes"][0]["primitives"][0].pop("targets")
    split_still(doc, min_vertices=1)
    assert glb(doc) == glb(before)
