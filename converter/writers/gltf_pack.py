"""Low-level glTF/GLB packing: a growing binary buffer with aligned views and accessors, GLB chunks."""

from __future__ import annotations

import base64
import json
import struct

import numpy as np

GLB_MAGIC = 0x46546C67
JSON_CHUNK = 0x4E4F534A
BIN_CHUNK = 0x004E4942
COMPONENT = {np.dtype(np.float32): 5126, np.dtype(np.int16): 5122, np.dtype(np.uint8): 5121,
             np.dtype(np.uint16): 5123, np.dtype(np.int8): 5120}
TYPES = {1: "SCALAR", 3: "VEC3", 4: "VEC4"}


class Packer:
    """Appends typed arrays to one binary buffer (index 0) and registers views and accessors in `doc`."""

    def __init__(self, doc: dict, blob: bytes = b"") -> None:
        self.doc = doc
        self.parts: list[bytes] = [blob] if blob else []
        self.size = len(blob)
        doc.setdefault("bufferViews", [])
        doc.setdefault("accessors", [])

    def _pad(self, align: int = 4) -> None:
        extra = (-self.size) % align
        if extra:
            self.parts.append(b"\0" * extra)
            self.size += extra

    def accessor(self, data: np.ndarray, *, normalized: bool = False, min_max: bool = False) -> int:
        """An accessor over `data` (count, components) or (count,); returns its index."""
        arr = np.ascontiguousarray(data)
        count = arr.shape[0]
        comps = 1 if arr.ndim == 1 else arr.shape[1]
        self._pad(4)
        raw = arr.tobytes()
        view = {"buffer": 0, "byteOffset": self.size, "byteLength": len(raw)}
        self.parts.append(raw)
        self.size += len(raw)
        self.doc["bufferViews"].append(view)
        acc = {"bufferView": len(self.doc["bufferViews"]) - 1, "componentType": COMPONENT[arr.dtype],
               "count": int(count), "type": TYPES[comps]}
        if normalized:
            acc["normalized"] = True
        if min_max:
            flat = arr.reshape(count, comps)
            acc["min"] = [_num(v) for v in flat.min(axis=0)]
            acc["max"] = [_num(v) for v in flat.max(axis=0)]
        self.doc["accessors"].append(acc)
        return len(self.doc["accessors"]) - 1

    def blob(self) -> bytes:
        self._pad(4)
        return b"".join(self.parts)


def _num(v) -> float | int:
    return int(v) if np.issubdtype(type(v), np.integer) else float(v)


def pack_glb(doc: dict, blob: bytes) -> bytes:
    doc = dict(doc)
    doc["buffers"] = [{"byteLength": len(blob)}] if blob else []
    js = json.dumps(doc, separators=(",", ":")).encode("utf-8")
    js += b" " * ((-len(js)) % 4)
    chunks = struct.pack("<II", len(js), JSON_CHUNK) + js
    if blob:
        chunks += struct.pack("<II", len(blob), BIN_CHUNK) + blob
    return struct.pack("<III", GLB_MAGIC, 2, 12 + len(chunks)) + chunks


def pack_gltf(doc: dict, blob: bytes) -> bytes:
    """Text glTF with the buffer as a base64 data URI (one self-contained file)."""
    doc = dict(doc)
    if blob:
        uri = "data:application/octet-stream;base64," + base64.b64encode(blob).decode("ascii")
        doc["buffers"] = [{"byteLength": len(blob), "uri": uri}]
    return json.dumps(doc, separators=(",", ":")).encode("utf-8")


def read_glb(data: bytes) -> tuple[dict, bytes]:
    """JSON document and binary chunk of a GLB file."""
    magic, version, length = struct.unpack_from("<III", data, 0)
    if magic != GLB_MAGIC or version != 2:
        raise ValueError("not a glTF 2.0 binary (GLB) file")
    offset, doc, blob = 12, None, b""
    while offset < min(length, len(data)):
        size, kind = struct.unpack_from("<II", data, offset)
        body = data[offset + 8 : offset + 8 + size]
        if kind == JSON_CHUNK:
            doc = json.loads(body.decode("utf-8"))
        elif kind == BIN_CHUNK:
            blob = bytes(body)
        offset += 8 + size
    if doc is None:
        raise ValueError("GLB file without a JSON chunk")
    return doc, blob
