"""converter/gltf: the document model, the writer's layout and the reader (GLB, text glTF, errors)."""

from __future__ import annotations

import base64
import json
import struct

import numpy as np
import pytest
from gltf_validator import problems, validate

from converter.avatar import avatar_path
from converter.gltf import (
    ARRAY_BUFFER,
    ELEMENT_ARRAY_BUFFER,
    Accessor,
    Document,
    GltfError,
    accessor_values,
    glb,
    gltf_text,
    pack,
    read_accessor,
    read_glb,
    read_gltf,
)


def _triangle(doc: Document) -> dict:
    """A one-triangle mesh on node 0 of `doc`; returns its primitive."""
    corners = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float64)
    pos = doc.accessor(corners, bounds=True, target=ARRAY_BUFFER)
    idx = doc.accessor(np.array([0, 1, 2], np.uint16), target=ELEMENT_ARRAY_BUFFER)
    prim = {"attributes": {"POSITION": pos}, "indices": idx}
    doc.json.update(meshes=[{"primitives": [prim]}], nodes=[{"mesh": 0}], scenes=[{"nodes": [0]}], scene=0)
    return prim


def test_added_data_get_indices_views_and_bounds_when_written():
    doc = Document()
    prim = _triangle(doc)
    js, blob = pack(doc)
    assert js["meshes"][0]["primitives"][0] == {"attributes": {"POSITION": 0}, "indices": 1}
    pos, idx = js["accessors"]
    assert pos == {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                   "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0]}
    assert idx == {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}
    assert js["bufferViews"] == [
        {"buffer": 0, "byteOffset": 0, "byteLength": 36, "target": ARRAY_BUFFER},
        {"buffer": 0, "byteOffset": 36, "byteLength": 6, "target": ELEMENT_ARRAY_BUFFER}]
    assert js["buffers"] == [{"byteLength": 44}] and len(blob) == 44  # padded to 4 bytes
    assert isinstance(prim["indices"], Accessor)  # writing leaves the document as it was


def test_views_are_four_byte_aligned_and_keep_the_order_of_addition():
    doc = Document()
    a = doc.accessor(np.array([1, 2, 3], np.uint8))
    c = doc.accessor(np.array([7.0], np.float32))
    b = doc.accessor(np.array([[1, 2]], np.int16), normalized=True)
    doc.insert_after(a, b)
    doc.json["x"] = [a, b, c]
    js, blob = pack(doc)
    assert js["x"] == [0, 1, 2]
    offsets = [v["byteOffset"] for v in js["bufferViews"]]
    assert offsets == [0, 4, 8] and all(o % 4 == 0 for o in offsets)
    assert js["accessors"][1]["normalized"] is True
    doc.remove(b)
    with pytest.raises(GltfError, match="not in it"):
        pack(doc)


def test_empty_lists_are_not_written_and_key_order_is_kept():
    doc = Document({"asset": {"version": "2.0"}, "nodes": [{"name": "a"}], "animations": []})
    js, blob = pack(doc)
    assert list(js) == ["asset", "nodes"] and blob == b""
    data = glb(doc)
    assert data[:4] == b"glTF" and struct.unpack_from("<I", data, 8)[0] == len(data)
    assert len(data) % 4 == 0 and read_glb(data).json["nodes"] == [{"name": "a"}]


def test_float64_arrays_are_stored_as_float32_but_kept_exact_until_written():
    doc = Document()
    x = np.array([0.1, 1 / 3])
    acc = doc.accessor(x)
    assert acc.values()[:, 0].tolist() == x.tolist()  # what passes see
    doc.json["x"] = acc
    back = read_glb(glb(doc))
    assert read_accessor(back, 0).dtype == np.float32
    assert accessor_values(back, 0)[:, 0].tolist() == x.astype(np.float32).astype(float).tolist()


def test_an_image_and_every_component_type_round_trip():
    doc = Document()
    types = (np.int8, np.uint8, np.int16, np.uint16, np.uint32)
    arrays = [np.arange(6, dtype=t).reshape(3, 2) for t in types]
    accs = [doc.accessor(a) for a in arrays]
    mat = doc.accessor(np.arange(32, dtype=np.float32).reshape(2, 16))
    img = doc.image(b"\x89PNG fake", "image/png")
    doc.json.update(x=accs + [mat], textures=[{"source": img}])
    back = read_glb(glb(doc))
    for k, a in enumerate(arrays):
        got = read_accessor(back, k)
        assert got.dtype == a.dtype and np.array_equal(got, a)
    assert back.json["accessors"][5]["type"] == "MAT4"
    assert back.json["textures"] == [{"source": 0}] and back.json["images"][0]["mimeType"] == "image/png"
    view = back.json["bufferViews"][back.json["images"][0]["bufferView"]]
    assert back.buffers[0][view["byteOffset"]:view["byteOffset"] + view["byteLength"]] == b"\x89PNG fake"


def test_normalized_integers_read_as_fractions():
    doc = Document()
    doc.json["x"] = [doc.accessor(np.array([-32768, -32767, 0, 32767], np.int16), normalized=True),
                     doc.accessor(np.array([0, 51, 255], np.uint8), normalized=True)]
    back = read_glb(glb(doc))
    assert accessor_values(back, 0)[:, 0].tolist() == [-1.0, -1.0, 0.0, 1.0]
    assert accessor_values(back, 1)[:, 0].tolist() == [0.0, 0.2, 1.0]


def test_writing_a_read_file_again_gives_the_same_bytes_and_appends_after_it():
    data = avatar_path().read_bytes()
    doc = read_glb(data)
    assert glb(doc) == data
    n_acc, n_views, size = len(doc.json["accessors"]), len(doc.json["bufferViews"]), len(doc.buffers[0])
    doc.json["extra"] = doc.accessor(np.ones((2, 3), np.float32))
    back = read_glb(glb(doc))
    assert back.json["extra"] == n_acc
    assert back.json["bufferViews"][:n_views] == doc.json["bufferViews"]  # the file's own views unchanged
    assert back.json["bufferViews"][n_views]["byteOffset"] >= size
    assert back.buffers[0][:size] == doc.buffers[0]
    assert np.array_equal(read_accessor(back, n_acc), np.ones((2, 3), np.float32))


def test_text_gltf_has_a_data_uri_and_reads_back(tmp_path):
    doc = Document()
    _triangle(doc)
    text = gltf_text(doc)
    js = json.loads(text)
    assert js["buffers"][0]["uri"].startswith("data:application/octet-stream;base64,")
    path = tmp_path / "t.gltf"
    path.write_bytes(text)
    back = read_gltf(path)
    assert accessor_values(back, 0).tolist() == [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    assert problems(validate(path)) == []
    glb_path = tmp_path / "t.glb"
    glb_path.write_bytes(glb(doc))
    assert problems(validate(glb_path)) == []


def _file_doc(views: list[dict], accessors: list[dict], blob: bytes) -> Document:
    return Document({"asset": {"version": "2.0"}, "bufferViews": views, "accessors": accessors,
                     "buffers": [{"byteLength": len(blob)}]}, [blob])


def test_reader_applies_byte_stride_offsets_and_sparse():
    # Two VEC3 float attributes interleaved in one view (stride 24), the second at byteOffset 12.
    a = np.arange(12, dtype=np.float32).reshape(4, 3)
    b = -a
    blob = np.concatenate([a, b], axis=1).tobytes()
    # A sparse accessor on top of `a`: rows 1 and 3 replaced.
    idx = np.array([1, 3], np.uint8).tobytes() + b"\0\0"
    vals = np.array([[9, 9, 9], [8, 8, 8]], np.float32).tobytes()
    blob2 = blob + idx + vals
    views = [{"buffer": 0, "byteOffset": 0, "byteLength": len(blob), "byteStride": 24},
             {"buffer": 0, "byteOffset": len(blob), "byteLength": 2},
             {"buffer": 0, "byteOffset": len(blob) + 4, "byteLength": len(vals)}]
    vec3 = {"componentType": 5126, "count": 4, "type": "VEC3"}
    doc = _file_doc(views, [
        {"bufferView": 0, **vec3},
        {"bufferView": 0, "byteOffset": 12, **vec3},
        {"bufferView": 0, **vec3, "sparse": {"count": 2, "indices": {"bufferView": 1, "componentType": 5121},
                                             "values": {"bufferView": 2}}},
        {**vec3, "sparse": {"count": 2, "indices": {"bufferView": 1, "componentType": 5121},
                            "values": {"bufferView": 2}}},
    ], blob2)
    assert np.array_equal(read_accessor(doc, 0), a)
    assert np.array_equal(read_accessor(doc, 1), b)
    want = a.copy()
    want[[1, 3]] = [[9, 9, 9], [8, 8, 8]]
    assert np.array_equal(read_accessor(doc, 2), want)
    zeros = np.zeros((4, 3), np.float32)
    zeros[[1, 3]] = [[9, 9, 9], [8, 8, 8]]
    assert np.array_equal(read_accessor(doc, 3), zeros)


@pytest.mark.parametrize(("accessor", "message"), [
    ({"bufferView": 0, "componentType": 5126, "count": 5, "type": "VEC3"}, "past the end of its bufferView"),
    ({"bufferView": 3, "componentType": 5126, "count": 1, "type": "VEC3"}, "bufferView 3 does not exist"),
    ({"bufferView": 0, "componentType": 5130, "count": 1, "type": "VEC3"}, "unknown componentType"),
    ({"componentType": 5126, "count": 2, "type": "VEC3", "sparse": {
        "count": 1, "indices": {"bufferView": 0, "componentType": 5123}, "values": {"bufferView": 0}}},
     "sparse indices beyond its count"),
])
def test_reader_refuses_accessors_outside_their_data(accessor, message):
    blob = np.full(12, 0xFF, np.uint8).tobytes()  # sparse index 0xFFFF, values NaN: both out of range
    doc = _file_doc([{"buffer": 0, "byteLength": 12}], [accessor], blob)
    with pytest.raises(GltfError, match=message):
        read_accessor(doc, 0, "x.glb")


def _glb_with(js: dict, blob: bytes | None = None) -> bytes:
    text = json.dumps(js).encode()
    text += b" " * ((-len(text)) % 4)
    body = struct.pack("<I4s", len(text), b"JSON") + text
    if blob is not None:
        body += struct.pack("<I4s", len(blob), b"BIN\0") + blob
    return b"glTF" + struct.pack("<II", 2, 12 + len(body)) + body


@pytest.mark.parametrize(("data", "message"), [
    (b"glTF\x01\0\0\0" + b"\0" * 16, "GLB version 1"),
    (b"not a GLB file at all", "not a GLB file"),
    (_glb_with({"asset": {"version": "2.0"}})[:-4], "cut short"),
    (_glb_with({"asset": {"version": "1.0"}}), "only glTF 2.0"),
    (_glb_with({"nodes": []}), "no asset.version"),
    (_glb_with({"asset": {"version": "2.0"}, "nodes": [3]}), "'nodes' is not a list of objects"),
    (_glb_with({"asset": {"version": "2.0"}, "buffers": [{"byteLength": 8}]}, b"1234"),
     "fewer than its byteLength"),
    (_glb_with({"asset": {"version": "2.0"}, "buffers": [{"byteLength": 4}]}), "no GLB binary chunk"),
    (_glb_with({"asset": {"version": "2.0"}, "buffers": [{"byteLength": 4, "uri": "x.bin"}]}),
     "only files beside a glTF file"),
])
def test_bad_glb_is_a_clear_error(data, message):
    with pytest.raises(GltfError, match=message):
        read_glb(data, "x.glb")


def test_text_gltf_buffers_from_files_and_uris_and_their_errors(tmp_path):
    (tmp_path / "my data.bin").write_bytes(b"abcd")
    ok = {"asset": {"version": "2.0"}, "buffers": [
        {"byteLength": 4, "uri": "my%20data.bin"},
        {"byteLength": 2, "uri": "data:application/octet-stream;base64," + base64.b64encode(b"xy").decode()}]}
    f = tmp_path / "a.gltf"
    f.write_text(json.dumps(ok))
    assert read_gltf(f).buffers == [b"abcd", b"xy"]
    for buffer, message in (
        ({"byteLength": 4, "uri": "missing.bin"}, "missing.bin' cannot be read"),
        ({"byteLength": 4, "uri": "http://example.org/a.bin"}, "only files beside"),
        ({"byteLength": 4, "uri": "data:text/plain,abcd"}, "not base64"),
        ({"byteLength": 4, "uri": "data:;base64,@@@@"}, "cannot be decoded"),
    ):
        f.write_text(json.dumps({"asset": {"version": "2.0"}, "buffers": [buffer]}))
        with pytest.raises(GltfError, match=message):
            read_gltf(f)
    f.write_text("{ not json")
    with pytest.raises(GltfError, match=r"a\.gltf: not a glTF/GLB file"):
        read_gltf(f)
    with pytest.raises(GltfError, match="cannot be read"):
        read_gltf(tmp_path / "none.glb")
