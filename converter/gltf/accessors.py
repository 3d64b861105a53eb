"""Accessor data of a `Document`: the file's own accessors decoded (byteStride, sparse, normalized
integers), the ones added in memory read from their arrays."""

from __future__ import annotations

import numpy as np

from . import meshopt
from .document import Accessor, Document, GltfError, as_float
from .spec import COMPONENT_DTYPES, TYPE_WIDTHS


def _get(items: list, index: object, what: str, where: str) -> dict:
    if not isinstance(index, int) or not 0 <= index < len(items):
        raise GltfError(f"{where}: {what} {index} does not exist")
    return items[index]


def _view_bytes(doc: Document, view_index: object, where: str) -> tuple[bytes, dict]:
    view = _get(doc.json["bufferViews"], view_index, "bufferView", where)
    compressed = (view.get("extensions") or {}).get(meshopt.EXTENSION)
    if compressed is not None:
        return _meshopt_view(doc, view_index, view, compressed, where), view
    buffer = view.get("buffer", 0)
    if not isinstance(buffer, int) or not 0 <= buffer < len(doc.buffers):
        raise GltfError(f"{where}: bufferView {view_index} names buffer {buffer}, which has no data")
    start, length = view.get("byteOffset", 0), view.get("byteLength", 0)
    data = doc.buffers[buffer]
    if start + length > len(data):
        raise GltfError(f"{where}: bufferView {view_index} reaches past the end of its buffer")
    return data[start:start + length], view


def _meshopt_view(doc: Document, index: object, view: dict, ext: dict, where: str) -> bytes:
    what = f"{where}: bufferView {index} ({meshopt.EXTENSION})"
    buffer = ext.get("buffer")
    if not isinstance(buffer, int) or not 0 <= buffer < len(doc.buffers):
        raise GltfError(f"{what} names buffer {buffer}, which has no data")
    start, length = ext.get("byteOffset", 0), ext.get("byteLength", 0)
    stream = doc.buffers[buffer][start:start + length]
    mode, count, stride = ext.get("mode"), ext.get("count", 0), ext.get("byteStride", 0)
    if ext.get("filter", "NONE") != "NONE" or mode not in ("ATTRIBUTES", "INDICES"):
        raise GltfError(f"{what}: mode {mode} with filter {ext.get('filter', 'NONE')} is not supported "
                        "(ATTRIBUTES and INDICES without a filter are)")
    if len(stream) != length or stride * count != view.get("byteLength"):
        raise GltfError(f"{what}: its sizes do not fit its buffers")
    try:
        if mode == "ATTRIBUTES":
            return meshopt.decode_attributes(stream, count, stride).tobytes()
        if stride not in (2, 4):
            raise meshopt.MeshoptError(f"INDICES with byteStride {stride}")
        return meshopt.decode_indices(stream, count).astype(np.uint16 if stride == 2 else np.uint32).tobytes()
    except meshopt.MeshoptError as e:
        raise GltfError(f"{what} cannot be decoded: {e}") from None


def _element(acc: dict, index: int, where: str) -> tuple[int, np.dtype, int]:
    ctype, kind = acc.get("componentType"), acc.get("type")
    if ctype not in COMPONENT_DTYPES or kind not in TYPE_WIDTHS:
        raise GltfError(f"{where}: accessor {index} has an unknown componentType/type ({ctype}, {kind})")
    dtype = COMPONENT_DTYPES[ctype]
    width = TYPE_WIDTHS[kind]
    if kind in ("MAT2", "MAT3") and dtype.itemsize < 4:
        raise GltfError(f"{where}: accessor {index}: {kind} of {dtype} (padded columns) is not supported")
    return ctype, dtype, width


def read_accessor(doc: Document, index: int, where: str = "glTF") -> np.ndarray:
    """Accessor `index` of the file as stored: (count, width) in its component dtype, byteStride and
    sparse applied; no bufferView means zeros."""
    acc = _get(doc.json["accessors"], index, "accessor", where)
    _, dtype, width = _element(acc, index, where)
    count = acc.get("count", 0)
    if not isinstance(count, int) or count < 0:
        raise GltfError(f"{where}: accessor {index} has a bad count {count!r}")
    item = width * dtype.itemsize
    out = np.zeros((count, width), dtype=dtype)
    if acc.get("bufferView") is not None and count:
        data, view = _view_bytes(doc, acc["bufferView"], where)
        start = acc.get("byteOffset", 0)
        stride = view.get("byteStride") or item
        need = start + stride * (count - 1) + item
        if need > len(data):
            raise GltfError(f"{where}: accessor {index} reaches past the end of its bufferView")
        raw = np.lib.stride_tricks.as_strided(
            np.frombuffer(data, dtype=np.uint8, count=need - start, offset=start),
            shape=(count, item), strides=(stride, 1))
        out = np.ascontiguousarray(raw).view(dtype).reshape(count, width).copy()
    sparse = acc.get("sparse")
    if sparse and sparse.get("count"):
        n = sparse["count"]
        ind, val = sparse.get("indices") or {}, sparse.get("values") or {}
        itype = COMPONENT_DTYPES.get(ind.get("componentType"))
        if itype is None or itype.kind != "u":
            raise GltfError(f"{where}: accessor {index} has sparse indices of a bad componentType")
        idata, _ = _view_bytes(doc, ind.get("bufferView"), where)
        vdata, _ = _view_bytes(doc, val.get("bufferView"), where)
        i0, v0 = ind.get("byteOffset", 0), val.get("byteOffset", 0)
        if i0 + n * itype.itemsize > len(idata) or v0 + n * item > len(vdata):
            raise GltfError(f"{where}: accessor {index}'s sparse data reach past their bufferViews")
        rows = np.frombuffer(idata, itype, n, i0).astype(np.int64)
        if rows.size and (rows.max() >= count):
            raise GltfError(f"{where}: accessor {index} has sparse indices beyond its count")
        out[rows] = np.frombuffer(vdata, dtype, n * width, v0).reshape(n, width)
    return out


def accessor_values(doc: Document, ref: int | Accessor, where: str = "glTF") -> np.ndarray:
    """An accessor as a reader sees it: float64 (count, width), normalized integers scaled to [-1, 1].
    `ref` is a file accessor's index or an accessor added in memory."""
    if isinstance(ref, Accessor):
        return ref.values()
    stored = read_accessor(doc, ref, where)  # checks that the accessor exists
    acc = doc.json["accessors"][ref]
    return as_float(stored, acc["componentType"], bool(acc.get("normalized")))
