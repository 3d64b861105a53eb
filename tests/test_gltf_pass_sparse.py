"""converter/gltf/passes/sparse.py: morph target deltas stored sparse; what the file then holds."""

from __future__ import annotations

import numpy as np
from gltf_validator import problems, validate

from converter.gltf import ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER, Document, glb, read_accessor, read_glb
from converter.gltf.passes import sparse_morph_targets


def _mesh(doc: Document, n: int, targets: list[np.ndarray]) -> dict:
    pos = np.zeros((n, 3), np.float32)
    pos[:, 0] = np.arange(n)
    pos[1::2, 1] = 1.0
    prim = {"attributes": {"POSITION": doc.accessor(pos, bounds=True, target=ARRAY_BUFFER)},
            "indices": doc.accessor(np.arange(3 * (n // 3), dtype=np.uint32), target=ELEMENT_ARRAY_BUFFER),
            "targets": [{"POSITION": doc.accessor(t, bounds=True)} for t in targets]}
    doc.json.update(meshes=[{"primitives": [prim]}], nodes=[{"mesh": 0}], scenes=[{"nodes": [0]}], scene=0)
    return prim


def test_targets_become_sparse_by_their_share_of_moving_rows(tmp_path):
    n = 12
    few, many, none = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3))
    few[[2, 7]] = [[0.1, 0, 0], [0, -0.2, 0.05]]
    many[:9] = 0.01
    doc = Document()
    prim = _mesh(doc, n, [few, many, none])
    sparse_morph_targets(doc, ratio=0.5)
    flags = [t["POSITION"].sparse for t in prim["targets"]]
    assert flags == [True, False, True]
    assert not prim["attributes"]["POSITION"].sparse  # only morph targets
    path = tmp_path / "m.glb"
    path.write_bytes(glb(doc))
    assert problems(validate(path)) == []
    back = read_glb(path.read_bytes())
    acc = back.json["accessors"]
    t_few, t_many, t_none = (acc[i] for i in (2, 3, 4))
    assert "bufferView" not in t_few and t_few["sparse"]["count"] == 2
    assert t_few["sparse"]["indices"]["componentType"] == 5123
    assert t_few["min"] == [0.0, np.float32(-0.2).item(), 0.0]  # bounds over the dense data, zeros included
    assert t_few["max"] == [np.float32(0.1).item(), 0.0, np.float32(0.05).item()]
    assert "bufferView" in t_many and "sparse" not in t_many
    assert "bufferView" not in t_none and "sparse" not in t_none and t_none["min"] == [0.0] * 3
    for i, dense in zip((2, 3, 4), (few, many, none), strict=True):
        assert np.array_equal(read_accessor(back, i), dense.astype(np.float32))


def test_ratio_one_makes_every_target_sparse_and_large_counts_use_32_bit_indices():
    n = 70000
    t = np.zeros((n, 3), np.float32)
    t[[5, 69999]] = 1.0
    full = np.ones((3, 3), np.float32)
    doc = Document()
    prim = _mesh(doc, n, [t])
    sparse_morph_targets(doc, ratio=1.0)
    assert prim["targets"][0]["POSITION"].sparse
    back = read_glb(glb(doc))
    assert back.json["accessors"][2]["sparse"]["indices"]["componentType"] == 5125
    assert np.array_equal(read_accessor(back, 2), t)
    doc = Document()
    prim = _mesh(doc, 3, [full])
    sparse_morph_targets(doc, ratio=1.0)
    assert prim["targets"][0]["POSITION"].sparse  # every row moves: still sparse at ratio 1
