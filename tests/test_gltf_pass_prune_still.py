"""converter/gltf/passes/prune_still.py: channels at rest dropped, still ones keyed once, the rest kept."""

from __future__ import annotations

import numpy as np

from converter.gltf import Document, glb, read_glb
from converter.gltf.passes import prune_still_channels
from converter.gltf.passes.prune_still import STILL

T = 5
REST = [0.0, 0.0, 0.38268343, 0.92387953]  # node 1's own rest rotation (45 deg about z)


def _doc(outputs: list[tuple[int, str, np.ndarray]], one_key: bool = True, interpolation: str = "LINEAR"):
    """Nodes 0 (identity rest), 1 (REST, translated) and 2 (a mesh with two morph targets at weight 0);
    an animation with one channel per (node, path, keys) on a shared time line."""
    doc = Document({"asset": {"version": "2.0"}, "nodes": [
        {"name": "root", "children": [1]}, {"name": "arm", "rotation": REST, "translation": [0, 1, 0]},
        {"name": "face", "mesh": 0}]})
    pos = doc.accessor(np.zeros((1, 3), np.float32), bounds=True)
    doc.json["meshes"] = [{"primitives": [{"attributes": {"POSITION": pos},
                                           "targets": [{"POSITION": pos}, {"POSITION": pos}]}]}]
    times = doc.accessor(np.arange(T) / 30.0, bounds=True)
    if one_key:
        doc.accessor(np.zeros(1), bounds=True)
    samplers, channels = [], []
    for node, path, keys in outputs:
        samplers.append({"input": times, "output": doc.accessor(keys), "interpolation": interpolation})
        channels.append({"sampler": len(samplers) - 1, "target": {"node": node, "path": path}})
    doc.json["animations"] = [{"samplers": samplers, "channels": channels}]
    return doc, times


def _moving(k: int = 4) -> np.ndarray:
    angles = np.linspace(0, 0.5, T)
    return np.stack([np.sin(angles / 2), 0 * angles, 0 * angles, np.cos(angles / 2)], axis=1)[:, :k]


def test_rest_channels_go_still_ones_get_one_key_moving_ones_stay():
    rest_arm = np.tile(REST, (T, 1))
    flipped = -np.tile([0, 0, 0, 1.0], (T, 1))  # -q is the same rotation as q: at rest
    held = np.tile([0.0, 0.1, 0.0, 0.99498744], (T, 1))
    at_home = np.tile([0.0, 1.0, 0.0], (T, 1))
    doc, times = _doc([(0, "rotation", flipped), (1, "rotation", rest_arm), (1, "translation", at_home),
                       (0, "rotation", _moving()), (1, "rotation", held), (2, "weights", np.zeros(2 * T))])
    anim = doc.json["animations"][0]
    moving_out = anim["samplers"][3]["output"]
    prune_still_channels(doc, anim)
    got = [(c["target"]["node"], c["target"]["path"]) for c in anim["channels"]]
    # translations are only collapsed (not in `drop`), even at rest
    assert got == [(1, "translation"), (0, "rotation"), (1, "rotation")]
    assert [c["sampler"] for c in anim["channels"]] == [0, 1, 2] and len(anim["samplers"]) == 3
    translation, moving, still = anim["samplers"]
    assert moving["output"] is moving_out and moving["input"] is times
    one = doc.added_accessors()[2]  # the document's one-key time accessor, shared
    assert translation["input"] is one and still["input"] is one
    assert still["output"].array.tolist() == [held[0].tolist()]
    # dropped outputs are no longer in the document; the file is valid and reads back
    assert len(doc.added_accessors()) == 1 + 2 + 3
    js = read_glb(glb(doc)).json
    assert len(js["accessors"]) == 6 and js["animations"][0]["samplers"][2]["input"] == 2


def test_tolerance_per_path_decides_still():
    step = STILL["rotation"]
    q = np.tile([0, 0, 0, 1.0], (T, 1))
    just_still, just_moving = q.copy(), q.copy()
    just_still[2, 0] = step * 0.99
    just_moving[2, 0] = step * 1.01
    doc, _ = _doc([(0, "rotation", just_still), (0, "rotation", just_moving)])
    anim = doc.json["animations"][0]
    prune_still_channels(doc, anim)
    assert len(anim["channels"]) == 1 and anim["samplers"][0]["output"].count == T
    doc, _ = _doc([(0, "rotation", just_moving)])
    prune_still_channels(doc, doc.json["animations"][0], tolerance={"rotation": 2 * step})
    # still within two steps: at rest, so kept only once, as the animation's one channel
    assert doc.json["animations"][0]["samplers"][0]["output"].count == 1


def test_a_one_key_input_is_added_after_the_time_line_when_the_document_has_none():
    doc, times = _doc([(1, "translation", np.tile([0.0, 2.0, 0.0], (T, 1))), (0, "rotation", _moving())],
                      one_key=False)
    anim = doc.json["animations"][0]
    prune_still_channels(doc, anim)
    added = doc.added_accessors()
    one = anim["samplers"][0]["input"]
    assert added[added.index(times) + 1] is one and one.bounds and one.array.tolist() == [[0.0]]


def test_weights_still_but_not_at_rest_are_kept_once():
    w = np.tile([0.5, 0.0], T)
    doc, _ = _doc([(2, "weights", w)])
    anim = doc.json["animations"][0]
    prune_still_channels(doc, anim)
    assert anim["samplers"][0]["output"].array[:, 0].tolist() == [0.5, 0.0]


def test_an_animation_at_rest_keeps_its_first_channel_once():
    doc, _ = _doc([(0, "rotation", np.tile([0, 0, 0, 1.0], (T, 1))), (2, "weights", np.zeros(2 * T))])
    anim = doc.json["animations"][0]
    prune_still_channels(doc, anim)
    assert [c["target"]["path"] for c in anim["channels"]] == ["rotation"]
    assert anim["samplers"][0]["output"].count == 1 and anim["samplers"][0]["input"].count == 1


def test_cubicspline_and_read_channels_are_left_alone():
    doc, _ = _doc([(0, "rotation", np.tile([0, 0, 0, 1.0], (3 * T, 1)))], interpolation="CUBICSPLINE")
    anim = doc.json["animations"][0]
    prune_still_channels(doc, anim)
    assert anim["samplers"][0]["output"].count == 3 * T
    read = read_glb(glb(_doc([(0, "rotation", np.tile([0, 0, 0, 1.0], (T, 1)))])[0]))
    before = json_of(read)
    prune_still_channels(read, read.json["animations"][0])
    assert json_of(read) == before


def json_of(doc: Document) -> str:
    import json

    return json.dumps(doc.json, sort_keys=True)
