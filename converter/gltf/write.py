"""Write a `Document` as GLB bytes or as text glTF (the buffer as a base64 data URI).

Layout: the file's own buffer first, unchanged (so its bufferViews stay valid), then the data added in
memory in `Document.added` order, each bufferView 4-byte aligned: one view per dense accessor, two
(indices, values) per sparse accessor with non-zero rows, none for an all-zero sparse one (glTF reads
an accessor without a bufferView as zeros), one per image. The JSON keeps the document's key order;
keys the writer adds ("buffers", "images") go last; empty top-level lists are left out (glTF forbids
them).
"""

from __future__ import annotations

import base64
import json
import struct

import numpy as np

from .document import Accessor, Document, GltfError, Image
from .spec import BIN_CHUNK, GLB_MAGIC, JSON_CHUNK, UNSIGNED_INT, UNSIGNED_SHORT


class _Buffer:
    """The one output buffer: appends aligned bufferViews to a view list."""

    def __init__(self, base: bytes, views: list[dict]) -> None:
        self.parts = [base] if base else []
        self.size = len(base)
        self.views = views

    def view(self, data: bytes, target: int | None = None) -> int:
        pad = (-self.size) % 4
        if pad:
            self.parts.append(b"\0" * pad)
            self.size += pad
        view: dict = {"buffer": 0, "byteOffset": self.size, "byteLength": len(data)}
        if target is not None:
            view["target"] = target
        self.parts.append(data)
        self.size += len(data)
        self.views.append(view)
        return len(self.views) - 1

    def bytes(self) -> bytes:
        pad = (-self.size) % 4
        return b"".join(self.parts) + b"\0" * pad


def _bounds(rows: np.ndarray) -> tuple[list, list]:
    if np.issubdtype(rows.dtype, np.integer):
        return [int(v) for v in rows.min(axis=0)], [int(v) for v in rows.max(axis=0)]
    return [float(v) for v in rows.min(axis=0)], [float(v) for v in rows.max(axis=0)]


def _accessor_json(acc: Accessor, buf: _Buffer) -> dict:
    data = acc.stored
    out: dict = {}
    if not acc.sparse:
        out["bufferView"] = buf.view(data.tobytes(), acc.target)
    out.update(componentType=acc.component_type, count=acc.count, type=acc.type)
    if acc.normalized:
        out["normalized"] = True
    if acc.sparse:
        rows = np.flatnonzero(np.any(data != 0, axis=1))
        if len(rows):
            short = acc.count <= 65535
            indices = buf.view(rows.astype(np.uint16 if short else np.uint32).tobytes())
            values = buf.view(np.ascontiguousarray(data[rows]).tobytes())
            itype = UNSIGNED_SHORT if short else UNSIGNED_INT
            out["sparse"] = {"count": len(rows), "indices": {"bufferView": indices, "componentType": itype},
                             "values": {"bufferView": values}}
    if acc.bounds and acc.count:
        out["min"], out["max"] = _bounds(data)
    return out


def _resolve(value, index: dict[int, int]):
    """A copy of a JSON value with every added object replaced by its index."""
    if isinstance(value, dict):
        return {k: _resolve(v, index) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_resolve(v, index) for v in value]
    if isinstance(value, Accessor | Image):
        try:
            return index[id(value)]
        except KeyError:
            raise GltfError(f"the document refers to an {type(value).__name__.lower()} that is not in it "
                            "(removed, or added to another document)") from None
    return value


def pack(doc: Document) -> tuple[dict, bytes]:
    """The JSON (indices resolved, "buffers" set without a uri) and the binary buffer."""
    if len(doc.buffers) > 1:
        raise GltfError(f"a document with {len(doc.buffers)} buffers cannot be written; one is expected")
    views = list(doc.json.get("bufferViews", []))
    accessors = list(doc.json.get("accessors", []))
    images = list(doc.json.get("images", []))
    buf = _Buffer(doc.buffers[0] if doc.buffers else b"", views)
    index: dict[int, int] = {}
    for item in doc.added:
        if isinstance(item, Accessor):
            index[id(item)] = len(accessors)
            accessors.append(_accessor_json(item, buf))
        else:
            index[id(item)] = len(images)
            images.append({"bufferView": buf.view(item.data), "mimeType": item.mime_type})
    out = _resolve({**doc.json, "bufferViews": views, "accessors": accessors, "images": images}, index)
    blob = buf.bytes()
    out["buffers"] = [{"byteLength": len(blob)}] if blob else []
    return {k: v for k, v in out.items() if not (isinstance(v, list) and not v)}, blob


def _dumps(doc: dict) -> bytes:
    return json.dumps(doc, separators=(",", ":"), default=_number).encode("utf-8")


def _number(value):
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not JSON")


def glb(doc: Document) -> bytes:
    """Binary glTF: a JSON chunk (space-padded) and a BIN chunk (zero-padded) when there is data."""
    js, blob = pack(doc)
    text = _dumps(js)
    text += b" " * ((-len(text)) % 4)
    chunks = struct.pack("<II", len(text), JSON_CHUNK) + text
    if blob:
        chunks += struct.pack("<II", len(blob), BIN_CHUNK) + blob
    return GLB_MAGIC + struct.pack("<II", 2, 12 + len(chunks)) + chunks


def gltf_text(doc: Document) -> bytes:
    """Text glTF with the buffer as a base64 data URI: one self-contained file."""
    js, blob = pack(doc)
    if blob:
        uri = "data:application/octet-stream;base64," + base64.b64encode(blob).decode("ascii")
        js["buffers"] = [{"byteLength": len(blob), "uri": uri}]
    return _dumps(js)

