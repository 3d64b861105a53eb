"""Write a `Document` as GLB bytes or as text glTF (the buffer as a base64 data URI).

Layout: the file's own buffer first, unchanged (so its bufferViews stay valid), then the data added in
memory in `Document.added` order, each bufferView 4-byte aligned: one view per dense accessor, two
(indices, values) per sparse accessor with non-zero rows, none for an all-zero sparse one (glTF reads
an accessor without a bufferView as zeros), one per image. The JSON keeps the document's key order;
keys the writer adds ("buffers", "images") go last; empty top-level lists are left out (glTF forbids
them).

An accessor with a `codec` (a `ViewCodec`, e.g. EXT_meshopt_compression) has its views compressed:
the compressed bytes go into buffer 0 and the view's extension points at them, while the view itself
lies in a fallback buffer that holds no data (the extension is then required), as the extension
defines. Fallback buffers a read file already has are kept (and extended).
"""

from __future__ import annotations

import base64
import json
import struct

import numpy as np

from .document import Accessor, Document, GltfError, Image, ViewCodec, fallback_extension
from .spec import (
    ARRAY_BUFFER,
    BIN_CHUNK,
    ELEMENT_ARRAY_BUFFER,
    GLB_MAGIC,
    JSON_CHUNK,
    UNSIGNED_INT,
    UNSIGNED_SHORT,
)


class _Buffer:
    """Buffer 0 of the output (appends aligned bufferViews) and the fallback buffers after it."""

    def __init__(self, base: bytes, views: list[dict], buffers: list[dict]) -> None:
        self.parts = [base] if base else []
        self.size = len(base)
        self.views = views
        self.buffers = [dict(b) for b in buffers]  # the JSON of buffers 1.. (fallbacks)
        self.extensions: list[str] = []  # extensions the added views use

    def _append(self, data: bytes) -> int:
        pad = (-self.size) % 4
        if pad:
            self.parts.append(b"\0" * pad)
            self.size += pad
        offset = self.size
        self.parts.append(data)
        self.size += len(data)
        return offset

    def _fallback(self, extension: str, length: int) -> tuple[int, int]:
        """(buffer index, byteOffset) of `length` bytes reserved in the extension's fallback buffer."""
        index = next((k for k, b in enumerate(self.buffers, 1) if fallback_extension(b) == extension), None)
        if index is None:
            self.buffers.append({"byteLength": 0, "extensions": {extension: {"fallback": True}}})
            index = len(self.buffers)
        buf = self.buffers[index - 1]
        offset = buf["byteLength"] + (-buf["byteLength"]) % 4
        buf["byteLength"] = offset + length
        return index, offset

    def view(self, elements: np.ndarray, target: int | None = None, codec: ViewCodec | None = None,
             indices: bool = False) -> int:
        """A view of (count, width) elements as stored; compressed when a codec takes it. Vertex data
        (target ARRAY_BUFFER) whose elements are not a multiple of 4 bytes (e.g. a VEC3 of bytes) are
        padded to one, with a byteStride, as glTF requires of vertex attributes."""
        raw = np.ascontiguousarray(elements)
        stride = None
        row = raw.view(np.uint8).reshape(len(raw), -1) if raw.size else None
        if target == ARRAY_BUFFER and row is not None and row.shape[1] % 4:
            stride = row.shape[1] + (-row.shape[1]) % 4
            raw = np.zeros((len(raw), stride), np.uint8)
            raw[:, :row.shape[1]] = row
        encoded = None
        if codec is not None and raw.size:
            encoded = codec.encode(raw.view(np.uint8).reshape(len(raw), -1), indices)
        view: dict
        if encoded is None:
            view = {"buffer": 0, "byteOffset": self._append(raw.tobytes()), "byteLength": raw.nbytes}
            if stride is not None:
                view["byteStride"] = stride
            if target is not None:
                view["target"] = target
        else:
            data, fields = encoded
            index, offset = self._fallback(codec.extension, raw.nbytes)
            view = {"buffer": index, "byteOffset": offset, "byteLength": raw.nbytes}
            if stride is not None:
                view["byteStride"] = stride
            if target is not None:
                view["target"] = target
            view["extensions"] = {codec.extension: {"buffer": 0, "byteOffset": self._append(data),
                                                    "byteLength": len(data), **fields}}
            if codec.extension not in self.extensions:
                self.extensions.append(codec.extension)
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
        out["bufferView"] = buf.view(data, acc.target, acc.codec, acc.target == ELEMENT_ARRAY_BUFFER)
    out.update(componentType=acc.component_type, count=acc.count, type=acc.type)
    if acc.normalized:
        out["normalized"] = True
    if acc.sparse:
        rows = np.flatnonzero(np.any(data != 0, axis=1))
        if len(rows):
            short = acc.count <= 65535
            indices = buf.view(rows.astype(np.uint16 if short else np.uint32)[:, None], codec=acc.codec,
                               indices=True)
            values = buf.view(data[rows], codec=acc.codec)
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


def _declare(js: dict, extensions: list[str]) -> dict:
    """`js` with the extensions in extensionsUsed and extensionsRequired (after "asset" when new)."""
    if not extensions:
        return js
    out: dict = {}
    for key, value in js.items():
        out[key] = value
        if key == "asset":
            for new in ("extensionsUsed", "extensionsRequired"):
                if new not in js:
                    out[new] = []
    for key in ("extensionsUsed", "extensionsRequired"):
        out[key] = list(js.get(key, [])) + [e for e in extensions if e not in js.get(key, [])]
    return out


def pack(doc: Document) -> tuple[dict, bytes]:
    """The JSON (indices resolved, "buffers" set without a uri) and the binary buffer 0."""
    extra = doc.json.get("buffers", [])[1:]
    if any(fallback_extension(b) is None for b in extra) or len(doc.buffers) > 1 + len(extra):
        raise GltfError("a document with more than one buffer of data cannot be written; one is expected")
    views = list(doc.json.get("bufferViews", []))
    accessors = list(doc.json.get("accessors", []))
    images = list(doc.json.get("images", []))
    buf = _Buffer(doc.buffers[0] if doc.buffers else b"", views, extra)
    index: dict[int, int] = {}
    for item in doc.added:
        if isinstance(item, Accessor):
            index[id(item)] = len(accessors)
            accessors.append(_accessor_json(item, buf))
        else:
            index[id(item)] = len(images)
            images.append({"bufferView": buf.view(np.frombuffer(item.data, np.uint8)[:, None]),
                           "mimeType": item.mime_type})
    out = _resolve({**doc.json, "bufferViews": views, "accessors": accessors, "images": images}, index)
    blob = buf.bytes()
    out["buffers"] = ([{"byteLength": len(blob)}] if blob or buf.buffers else []) + buf.buffers
    out = _declare(out, buf.extensions)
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
        js["buffers"][0] = {"byteLength": len(blob), "uri": uri}
    return _dumps(js)
