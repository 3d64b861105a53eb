"""converter/gltf/meshopt.py and passes/meshopt.py: EXT_meshopt_compression streams decode to the exact
bytes with meshoptimizer's own decoder (three.js's MeshoptDecoder, in node), a compressed file loads
in three.js's GLTFLoader and in our reader with the same data, and the validator reports no problem."""

from __future__ import annotations

import base64
import json
import shutil
import subprocess

import numpy as np
import pytest
from gltf_validator import problems, validate

from converter.avatar import avatar_path
from converter.gltf import (
    ARRAY_BUFFER,
    ELEMENT_ARRAY_BUFFER,
    Document,
    GltfError,
    glb,
    pack,
    read_accessor,
    read_glb,
)
from converter.gltf import meshopt as mo
from converter.gltf.passes import meshopt_compress, sparse_morph_targets
from tests.conftest import ROOT


def _node(script: str, *args: str, stdin: bytes | None = None) -> bytes:
    node = shutil.which("node")
    if node is None or not (ROOT / "node_modules" / "three").is_dir():
        pytest.skip("node or node_modules/three is missing (run `make setup`)")
    proc = subprocess.run([node, str(ROOT / "scripts" / script), *args], input=stdin, cwd=ROOT,
                          capture_output=True, timeout=300)
    assert proc.returncode == 0, proc.stderr.decode()
    return proc.stdout


def _cases() -> list[tuple[str, np.ndarray]]:
    rng = np.random.default_rng(0)
    out = []
    for stride in (4, 8, 12, 16, 64, 256):
        for count in (1, 5, 16, 17, 300, 1000):
            smooth = np.cumsum(rng.normal(0, 0.01, (count, stride // 4)), axis=0).astype(np.float32)
            out += [("ATTRIBUTES", smooth.view(np.uint8).reshape(count, stride)),
                    ("ATTRIBUTES", rng.integers(0, 256, (count, stride), dtype=np.uint8)),
                    ("ATTRIBUTES", np.zeros((count, stride), np.uint8)),
                    ("ATTRIBUTES", rng.integers(0, 3, (count, stride)).astype(np.uint8))]
    for count in (1, 3, 1000):
        for top in (3, 70000, 2 ** 30):
            out.append(("INDICES", rng.integers(0, top, count).astype(np.uint32)))
        out.append(("INDICES", np.arange(count, dtype=np.uint16)))
    return out


def _encode(mode: str, data: np.ndarray) -> bytes:
    return mo.encode_attributes(data) if mode == "ATTRIBUTES" else mo.encode_indices(data)


def test_streams_decode_exactly_with_meshoptimizers_decoder_and_ours():
    cases = _cases()
    jobs = [{"mode": m, "count": len(d), "size": d.shape[1] if m == "ATTRIBUTES" else d.itemsize,
             "data": base64.b64encode(_encode(m, d)).decode()} for m, d in cases]
    decoded = json.loads(_node("meshopt-decode.mjs", stdin=json.dumps(jobs).encode()))
    for (mode, data), job, got in zip(cases, jobs, decoded, strict=True):
        assert not isinstance(got, dict), (mode, data.shape, got)
        want = np.ascontiguousarray(data).view(np.uint8).ravel()
        assert np.array_equal(np.frombuffer(base64.b64decode(got), np.uint8), want), (mode, data.shape)
        stream = base64.b64decode(job["data"])
        ours = (mo.decode_attributes(stream, *data.shape) if mode == "ATTRIBUTES"
                else mo.decode_indices(stream, len(data)).astype(data.dtype))
        assert np.array_equal(np.ascontiguousarray(ours).view(np.uint8).ravel(), want), (mode, data.shape)


def test_bad_streams_are_refused():
    good = mo.encode_attributes(np.arange(64, dtype=np.uint8).reshape(16, 4))
    with pytest.raises(mo.MeshoptError, match="header byte"):
        mo.decode_attributes(b"\x00" + good[1:], 16, 4)
    with pytest.raises(mo.MeshoptError):
        mo.decode_attributes(good[:20] + good[-32:], 16, 4)
    with pytest.raises(mo.MeshoptError, match="multiple of 4"):
        mo.encode_attributes(np.zeros((3, 6), np.uint8))
    with pytest.raises(mo.MeshoptError, match="2\\^30"):
        mo.encode_indices(np.array([0, 2 ** 31], np.uint32))
    with pytest.raises(mo.MeshoptError, match="holds 2 indices"):
        mo.decode_indices(mo.encode_indices(np.array([1, 2], np.uint32)), 3)


def _avatar_mesh() -> tuple[Document, dict[str, np.ndarray]]:
    """A document with the avatar's skin primitive (no texture: node cannot decode images): positions,
    normals, uvs, indices and three sparse morph targets, compressed."""
    avatar = read_glb(avatar_path().read_bytes())
    prim = avatar.json["meshes"][0]["primitives"][0]
    arrays = {name: read_accessor(avatar, prim["attributes"][name])
              for name in ("POSITION", "NORMAL", "TEXCOORD_0")}
    arrays["indices"] = read_accessor(avatar, prim["indices"])[:, 0]
    targets = [read_accessor(avatar, t["POSITION"]) for t in prim["targets"][:3]]
    doc = Document()
    attributes = {name: doc.accessor(a, target=ARRAY_BUFFER, bounds=name == "POSITION")
                  for name, a in arrays.items() if name != "indices"}
    indices = doc.accessor(arrays["indices"], target=ELEMENT_ARRAY_BUFFER)
    doc.json.update(meshes=[{"name": "skin", "primitives": [
        {"attributes": attributes, "indices": indices,
         "targets": [{"POSITION": doc.accessor(t, bounds=True)} for t in targets]}]}],
        nodes=[{"name": "skin", "mesh": 0}], scenes=[{"nodes": [0]}], scene=0)
    sparse_morph_targets(doc, ratio=1.0)
    meshopt_compress(doc)
    for k, t in enumerate(targets):
        arrays[f"target{k}"] = t
    return doc, arrays


def test_a_compressed_mesh_loads_in_three_js_and_in_our_reader(tmp_path):
    doc, arrays = _avatar_mesh()
    path = tmp_path / "skin.glb"
    path.write_bytes(glb(doc))
    js, blob = pack(doc)
    assert js["extensionsUsed"] == js["extensionsRequired"] == ["EXT_meshopt_compression"]
    assert js["buffers"][1] == {"byteLength": js["buffers"][1]["byteLength"],
                                "extensions": {"EXT_meshopt_compression": {"fallback": True}}}
    modes = [v["extensions"]["EXT_meshopt_compression"]["mode"] for v in js["bufferViews"]]
    assert modes.count("INDICES") == 1 + 3 and modes.count("ATTRIBUTES") == 3 + 3  # sparse: both views
    assert all(v["buffer"] == 1 for v in js["bufferViews"])
    raw = sum(a.nbytes for a in arrays.values())
    assert len(blob) < 0.8 * raw
    report = validate(path)
    assert problems(report) == [], problems(report)
    (mesh,) = json.loads(_node("three-load-gltf.mjs", str(path)))

    def three(key: str, dtype, width: int) -> np.ndarray:
        return np.frombuffer(base64.b64decode(key), dtype).reshape(-1, width)

    attributes = mesh["attributes"]
    assert np.array_equal(three(attributes["position"], np.float32, 3), arrays["POSITION"])
    assert np.array_equal(three(attributes["normal"], np.float32, 3), arrays["NORMAL"])
    assert np.array_equal(three(attributes["uv"], np.float32, 2), arrays["TEXCOORD_0"])
    assert np.array_equal(three(mesh["index"], np.uint16, 1)[:, 0], arrays["indices"])
    for k, morph in enumerate(mesh["morphs"]):
        assert np.array_equal(three(morph, np.float32, 3), arrays[f"target{k}"])
    back = read_glb(path.read_bytes())
    for i, key in enumerate(["POSITION", "NORMAL", "TEXCOORD_0"]):
        assert np.array_equal(read_accessor(back, i), arrays[key])
    assert np.array_equal(read_accessor(back, 3)[:, 0], arrays["indices"])
    for k in range(3):
        assert np.array_equal(read_accessor(back, 4 + k), arrays[f"target{k}"])


def test_a_compressed_file_is_kept_when_written_again_and_its_fallback_grows():
    doc, _ = _avatar_mesh()
    data = glb(doc)
    back = read_glb(data)
    assert glb(back) == data
    fallback = back.json["buffers"][1]["byteLength"]
    extra = back.accessor(np.tile(np.linspace(0, 1, 40, dtype=np.float32)[:, None], (1, 4)))
    extra.codec = doc.added_accessors()[0].codec
    back.json["extra"] = extra
    again = read_glb(glb(back))
    assert len(again.json["buffers"]) == 2 and again.json["buffers"][1]["byteLength"] == fallback + 640
    assert again.json["extensionsUsed"] == ["EXT_meshopt_compression"]
    assert np.array_equal(read_accessor(again, again.json["extra"]), extra.array)


def test_views_the_codec_cannot_take_stay_as_they_are():
    doc = Document()
    rng = np.random.default_rng(3)
    accs = [doc.accessor(np.arange(12, dtype=np.uint8), target=ELEMENT_ARRAY_BUFFER),  # 1-byte indices
            doc.accessor(np.ones((10, 3), np.uint16)),  # 6-byte elements
            doc.accessor(rng.integers(0, 256, (64, 4), dtype=np.uint8))]  # noise: the code is not smaller
    doc.json["x"] = accs
    meshopt_compress(doc)
    js, _ = pack(doc)
    assert all("extensions" not in v and v["buffer"] == 0 for v in js["bufferViews"])
    assert "extensionsUsed" not in js and len(js["buffers"]) == 1


@pytest.mark.parametrize(("change", "message"), [
    ({"filter": "OCTAHEDRAL"}, "not supported"),
    ({"mode": "TRIANGLES"}, "not supported"),
    ({"count": 7}, "sizes do not fit"),
    ({"byteOffset": 1}, "cannot be decoded"),
])
def test_unsupported_or_broken_compressed_views_are_clear_errors(change, message):
    doc = Document()
    doc.json["x"] = doc.accessor(np.cumsum(np.ones((40, 3), np.float32), axis=0))
    meshopt_compress(doc)
    js, blob = pack(doc)
    js["bufferViews"][0]["extensions"]["EXT_meshopt_compression"].update(change)
    back = Document(js, [blob, b""])
    with pytest.raises(GltfError, match=message):
        read_accessor(back, 0, "m.glb")
