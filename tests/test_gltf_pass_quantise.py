"""converter/gltf/passes/quantise.py: rotations to normalized shorts, weights to normalized bytes."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from converter.gltf import Document, accessor_values, glb, read_glb
from converter.gltf.passes import quantise_rotations, quantise_weights


def _doc() -> tuple[Document, dict]:
    doc = Document({"asset": {"version": "2.0"}, "nodes": [{"name": "a"}, {"name": "face", "mesh": 0}]})
    times = doc.accessor(np.arange(4) / 10.0, bounds=True)
    q = Rotation.random(4, random_state=1).as_quat()
    w = np.array([[0.0, 1.2], [0.5, -0.1], [0.25, 1 / 3], [0.998, 0.002]]).ravel()
    t = np.arange(12.0).reshape(4, 3)
    outs = [("rotation", 0, q), ("weights", 1, w), ("translation", 0, t)]
    anim = {"samplers": [{"input": times, "output": doc.accessor(v)} for _, _, v in outs],
            "channels": [{"sampler": k, "target": {"node": n, "path": p}}
                         for k, (p, n, _) in enumerate(outs)]}
    doc.json["animations"] = [anim]
    return doc, anim


def test_rotations_become_normalized_shorts_rounded_from_the_exact_values():
    doc, anim = _doc()
    exact = anim["samplers"][0]["output"].array.copy()
    quantise_rotations(doc, anim)
    out = anim["samplers"][0]["output"]
    assert out.component_type == 5122 and out.normalized and out.array.dtype == np.int16
    assert np.array_equal(out.array, np.round(exact * 32767).astype(np.int16))
    assert np.abs(out.values() - exact).max() <= 0.5 / 32767
    assert anim["samplers"][1]["output"].component_type == 5126  # weights untouched
    assert anim["samplers"][2]["output"].component_type == 5126  # translations are never quantised
    again = out.array.copy()
    quantise_rotations(doc, anim)  # idempotent: only float outputs are changed
    assert np.array_equal(out.array, again)


def test_weights_become_normalized_bytes_clamped_to_0_1():
    doc, anim = _doc()
    quantise_weights(doc, anim)
    out = anim["samplers"][1]["output"]
    assert out.component_type == 5121 and out.normalized
    assert out.array[:, 0].tolist() == [0, 255, 128, 0, 64, 85, 254, 1]
    assert anim["samplers"][0]["output"].component_type == 5126


def test_quantised_outputs_are_written_and_read_back():
    doc, anim = _doc()
    exact = anim["samplers"][0]["output"].array.copy()
    quantise_rotations(doc, anim)
    quantise_weights(doc, anim)
    back = read_glb(glb(doc))
    acc = back.json["accessors"]
    assert [acc[i]["componentType"] for i in (1, 2, 3)] == [5122, 5121, 5126]
    assert acc[1]["normalized"] and acc[2]["normalized"] and "normalized" not in acc[3]
    assert np.abs(accessor_values(back, 1) - exact).max() <= 0.5 / 32767
