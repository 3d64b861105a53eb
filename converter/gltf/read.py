"""Read glTF 2.0 into a `Document`: GLB bytes or files, text glTF with data URIs or .bin files beside it.

The one glTF reader of the project (avatar info, the animation writer's embedded avatar, glTF/VRMA clip
import, a user's avatar rig on the server, the tests). Errors are `GltfError`s naming the file.
"""

from __future__ import annotations

import base64
import binascii
import json
import struct
from pathlib import Path
from urllib.parse import unquote

from .document import Document, GltfError, fallback_extension
from .spec import BIN_CHUNK, GLB_MAGIC, JSON_CHUNK

# Top-level properties that are arrays of objects (glTF 2.0 schema).
_ARRAYS = ("accessors", "animations", "buffers", "bufferViews", "cameras", "images", "materials", "meshes",
           "nodes", "samplers", "scenes", "skins", "textures")


def check_structure(js: object, where: str) -> dict:
    """`js` if it is a glTF JSON object whose top-level arrays hold objects; else a GltfError."""
    if not isinstance(js, dict):
        raise GltfError(f"{where}: the glTF JSON is not an object")
    for key in _ARRAYS:
        items = js.get(key, [])
        if not isinstance(items, list) or not all(isinstance(x, dict) for x in items):
            raise GltfError(f"{where}: '{key}' is not a list of objects")
    for key in ("asset", "extensions"):
        if key in js and not isinstance(js[key], dict):
            raise GltfError(f"{where}: '{key}' is not an object")
    return js


def _check_version(js: dict, where: str) -> None:
    version = str((js.get("asset") or {}).get("version", ""))
    if not version:
        raise GltfError(f"{where}: not a glTF file (no asset.version)")
    if not version.startswith("2"):
        raise GltfError(f"{where}: glTF version {version!r}; only glTF 2.0 is read")


def _glb_chunks(data: bytes, where: str) -> tuple[dict, bytes | None]:
    if len(data) < 20 or data[:4] != GLB_MAGIC:
        raise GltfError(f"{where}: not a GLB file (no glTF header)")
    version, length = struct.unpack_from("<II", data, 4)
    if version != 2:
        raise GltfError(f"{where}: GLB version {version}; only glTF 2.0 is read")
    end = min(length, len(data))
    offset, js, blob = 12, None, None
    while offset + 8 <= end:
        size, kind = struct.unpack_from("<II", data, offset)
        body = data[offset + 8: offset + 8 + size]
        if len(body) < size:
            raise GltfError(f"{where}: the GLB is cut short (a chunk of {size} bytes is incomplete)")
        if kind == JSON_CHUNK and js is None:
            try:
                js = json.loads(body.decode("utf-8"))
            except (UnicodeDecodeError, json.JSONDecodeError) as e:
                raise GltfError(f"{where}: the GLB's JSON chunk cannot be read ({e})") from None
        elif kind == BIN_CHUNK and blob is None:
            blob = bytes(body)
        offset += 8 + size
    if js is None:
        raise GltfError(f"{where}: a GLB without a JSON chunk")
    return js, blob


def _buffer(buf: dict, k: int, blob: bytes | None, folder: Path | None, where: str) -> bytes:
    uri = buf.get("uri")
    if uri is None and (k != 0 or blob is None) and fallback_extension(buf):
        return b""  # a compression extension's placeholder: its views decode from another buffer
    if uri is None:
        if k != 0 or blob is None:
            raise GltfError(f"{where}: buffer {k} has no uri and there is no GLB binary chunk for it")
        data = blob
    elif uri.startswith("data:"):
        head, _, payload = uri.partition(",")
        if not head.endswith(";base64"):
            raise GltfError(f"{where}: buffer {k}'s data URI is not base64")
        try:
            data = base64.b64decode(payload, validate=True)
        except binascii.Error as e:
            raise GltfError(f"{where}: buffer {k}'s data URI cannot be decoded ({e})") from None
    else:
        if folder is None or ":" in uri.split("/")[0]:
            raise GltfError(f"{where}: buffer {k} refers to {uri!r}; only files beside a glTF file are read")
        path = folder / unquote(uri)
        try:
            data = path.read_bytes()
        except OSError as e:
            raise GltfError(f"{where}: buffer {k}'s file {uri!r} cannot be read ({e.strerror})") from None
    length = buf.get("byteLength")
    if not isinstance(length, int) or length > len(data):
        raise GltfError(f"{where}: buffer {k} holds {len(data)} bytes, fewer than its byteLength {length}")
    return data[:length]


def _document(js: object, blob: bytes | None, folder: Path | None, where: str) -> Document:
    js = check_structure(js, where)
    _check_version(js, where)
    buffers = [_buffer(b, k, blob, folder, where) for k, b in enumerate(js.get("buffers", []))]
    return Document(js, buffers)


def read_glb(data: bytes, where: str = "the GLB") -> Document:
    """A GLB file's document (its BIN chunk is buffer 0)."""
    js, blob = _glb_chunks(bytes(data), where)
    return _document(js, blob, None, where)


def read_gltf(path: str | Path) -> Document:
    """A .glb/.vrma (binary, told by its content) or text .gltf file's document, buffers loaded."""
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as e:
        raise GltfError(f"{p}: cannot be read ({e.strerror})") from None
    if data[:4] == GLB_MAGIC:
        js, blob = _glb_chunks(data, str(p))
        return _document(js, blob, None, str(p))
    try:
        js = json.loads(data.decode("utf-8-sig"))
    except (UnicodeDecodeError, json.JSONDecodeError):
        raise GltfError(f"{p}: not a glTF/GLB file (neither a GLB header nor JSON)") from None
    return _document(js, None, p.parent, str(p))
