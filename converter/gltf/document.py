"""The glTF document in memory: the JSON tree, the file's own buffers, and the binary data added since.

A `Document` is what the reader returns and what the writer takes. Its `json` is the glTF JSON as plain
dicts and lists; integers in it index the file's own accessors, bufferViews and images. Binary data
added in memory are objects, `Accessor` (a numpy array and how to store it) and `Image` (encoded
bytes), placed in the JSON tree where their index belongs (e.g. `{"POSITION": accessor}`). They get
their indices, bufferViews and buffer offsets only when written (converter/gltf/write.py), after the
file's own, in the order of `Document.added`: so passes (converter/gltf/passes/) can change, insert
or drop them freely without renumbering anything.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from .spec import COMPONENT_DTYPES, FLOAT, NORMALIZED_MAX, TYPE_WIDTHS

_TYPE_OF_WIDTH = {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4", 16: "MAT4"}


class GltfError(ValueError):
    """A glTF file or document that cannot be used (the message names it)."""


def component_type_of(dtype: np.dtype) -> int:
    """The glTF component type a numpy dtype is stored as (float64 is stored as float32)."""
    dtype = np.dtype(dtype)
    if dtype == np.float64:
        return FLOAT
    for ctype, d in COMPONENT_DTYPES.items():
        if d == dtype:
            return ctype
    raise TypeError(f"glTF has no component type for {dtype}")


def as_float(stored: np.ndarray, component_type: int, normalized: bool) -> np.ndarray:
    """Stored accessor values as float64, normalized integers scaled to [-1, 1]."""
    out = stored.astype(np.float64)
    if normalized and component_type in NORMALIZED_MAX:
        out = np.maximum(out / NORMALIZED_MAX[component_type], -1.0)
    return out


def fallback_extension(buffer: dict) -> str | None:
    """The extension a data-less fallback buffer belongs to ({"extensions": {X: {"fallback": true}}})."""
    for name, ext in (buffer.get("extensions") or {}).items():
        if isinstance(ext, dict) and ext.get("fallback") is True and "uri" not in buffer:
            return name
    return None


class ViewCodec(Protocol):
    """Compresses the bufferViews of an accessor into a bufferView extension (converter/gltf/write.py
    stores the result; e.g. converter/gltf/passes/meshopt.py)."""

    extension: str

    def encode(self, elements: np.ndarray, indices: bool) -> tuple[bytes, dict] | None:
        """(count, element size) uint8 elements of one view (`indices`: an index buffer or sparse
        indices) -> the compressed bytes and the extension's fields besides buffer, byteOffset and
        byteLength; None to store the view as it is."""
        ...


@dataclass(eq=False)
class Accessor:
    """A typed array added to a document. `array` (count, width) keeps the precision it was computed in
    (float64 included) until written, so passes such as quantisation start from the exact values."""

    array: np.ndarray
    component_type: int
    type: str
    normalized: bool = False
    bounds: bool = False  # write min/max (glTF needs them on POSITION and animation inputs)
    target: int | None = None  # its bufferView's target (ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER)
    sparse: bool = False  # store only the non-zero rows (converter/gltf/passes/sparse.py decides)
    codec: ViewCodec | None = None  # compress its views (converter/gltf/passes/meshopt.py)

    @property
    def count(self) -> int:
        return int(self.array.shape[0])

    @property
    def stored(self) -> np.ndarray:
        """The values as they will be written: (count, width) in the component type's dtype."""
        return np.ascontiguousarray(self.array, dtype=COMPONENT_DTYPES[self.component_type])

    def values(self) -> np.ndarray:
        """The values as float64 (count, width): floats at the precision held, integers as stored,
        normalized ones scaled to [-1, 1]."""
        if self.component_type == FLOAT:
            return self.array.astype(np.float64)
        return as_float(self.stored, self.component_type, self.normalized)


@dataclass(eq=False)
class Image:
    """An encoded image (e.g. PNG bytes) stored in the buffer."""

    data: bytes
    mime_type: str


class Document:
    """See the module docstring. `buffers` are the file's buffers (bytes, in order); a document made in
    memory has none. `json` always holds the lists "bufferViews" and "accessors" (empty ones are not
    written)."""

    def __init__(self, json: dict | None = None, buffers: list[bytes] | None = None) -> None:
        self.json: dict = json if json is not None else {"asset": {"version": "2.0"}}
        self.json.setdefault("bufferViews", [])
        self.json.setdefault("accessors", [])
        self.buffers: list[bytes] = list(buffers or [])
        self.added: list[Accessor | Image] = []

    def accessor(self, array: np.ndarray, *, normalized: bool = False, bounds: bool = False,
                 target: int | None = None, type: str | None = None,
                 component_type: int | None = None) -> Accessor:
        """Add an accessor over `array` ((count,) or (count, width)); the dtype picks the component type
        unless given, the width the type ("SCALAR", "VEC2".."VEC4", "MAT4") unless given."""
        acc = make_accessor(array, normalized=normalized, bounds=bounds, target=target, type=type,
                            component_type=component_type)
        self.added.append(acc)
        return acc

    def image(self, data: bytes, mime_type: str) -> Image:
        img = Image(bytes(data), mime_type)
        self.added.append(img)
        return img

    def insert_after(self, anchor: Accessor | Image, item: Accessor | Image) -> None:
        """Place `item` (new, or moved if already added) right after `anchor`: its index and data follow
        the anchor's when written."""
        self.added = [x for x in self.added if x is not item]
        self.added.insert(next(i for i, x in enumerate(self.added) if x is anchor) + 1, item)

    def remove(self, item: Accessor | Image) -> None:
        self.added = [x for x in self.added if x is not item]

    def added_accessors(self) -> list[Accessor]:
        return [a for a in self.added if isinstance(a, Accessor)]

    def drop_unreferenced(self, items: list[Accessor | Image]) -> None:
        """Remove those of `items` that nothing in `json` refers to any more."""
        used = {id(x) for x in references(self.json)}
        drop = {id(x) for x in items} - used
        self.added = [x for x in self.added if id(x) not in drop]


def references(value: object):
    """Every added object (Accessor, Image) a JSON value refers to, depth first."""
    if isinstance(value, dict):
        for v in value.values():
            yield from references(v)
    elif isinstance(value, list | tuple):
        for v in value:
            yield from references(v)
    elif isinstance(value, Accessor | Image):
        yield value


def make_accessor(array: np.ndarray, *, normalized: bool = False, bounds: bool = False,
                  target: int | None = None, type: str | None = None,
                  component_type: int | None = None) -> Accessor:
    """An accessor not yet in any document (see `Document.accessor`)."""
    a = np.asarray(array)
    if a.ndim == 1:
        a = a.reshape(-1, 1)
    if a.ndim != 2:
        raise ValueError(f"an accessor needs a (count,) or (count, width) array, not shape {a.shape}")
    kind = type or _TYPE_OF_WIDTH.get(a.shape[1])
    if kind not in TYPE_WIDTHS or TYPE_WIDTHS[kind] != a.shape[1]:
        raise ValueError(f"no glTF accessor type {kind!r} for rows of {a.shape[1]} values")
    ctype = component_type if component_type is not None else component_type_of(a.dtype)
    return Accessor(a, ctype, kind, normalized=normalized, bounds=bounds, target=target)
