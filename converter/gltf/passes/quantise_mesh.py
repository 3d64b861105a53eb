"""Pass: mesh data as small integers (KHR_mesh_quantization), so meshopt and gzip/brotli shrink them.

Per primitive, for float data added in memory:
- NORMAL: normalized int8 (a step of 1/127; padded to 4 bytes a vertex by the writer);
- TEXCOORD_0 within [0, 1]: normalized uint16 (1/65535);
- WEIGHTS_0: normalized uint16, each vertex's weights summing to exactly 1 (largest remainders);
- JOINTS_0 below 256: uint8 (core glTF);
- morph target POSITION deltas within [-1, 1] m: normalized int16 (30 micrometres); NORMAL deltas:
  normalized int8;
- POSITION stays float32 (a skinned mesh could only be dequantised through its inverse bind
  matrices), rounded to a grid of 2^-16 m (15 micrometres) so its low bytes are zero and compress.
The file then requires KHR_mesh_quantization (three.js, Blender and the validator read it).
"""

from __future__ import annotations

import numpy as np

from ..document import Accessor, Document
from ..spec import BYTE, FLOAT, SHORT, UNSIGNED_BYTE, UNSIGNED_SHORT

EXTENSION = "KHR_mesh_quantization"
POSITION_GRID = 2.0 ** -16


def _floats(acc: object) -> Accessor | None:
    return acc if isinstance(acc, Accessor) and acc.component_type == FLOAT and acc.count else None


def _signed(acc: Accessor, steps: int, dtype: type, ctype: int) -> bool:
    values = acc.values()
    if np.abs(values).max() > 1.0:
        return False
    acc.array = np.round(values * steps).astype(dtype)
    acc.component_type, acc.normalized = ctype, True
    return True


def _uv(acc: Accessor) -> bool:
    values = acc.values()
    if values.min() < 0.0 or values.max() > 1.0:
        return False
    acc.array = np.round(values * 65535).astype(np.uint16)
    acc.component_type, acc.normalized = UNSIGNED_SHORT, True
    return True


def exact_weights(weights: np.ndarray, total: int) -> np.ndarray:
    """(V, 4) weights summing to 1 -> integers summing to exactly `total` per vertex (the largest
    remainders get the units rounding down left over)."""
    w = np.clip(weights, 0.0, None)
    w = w / np.maximum(w.sum(axis=1, keepdims=True), 1e-12) * total
    out = np.floor(w).astype(np.int64)
    short = total - out.sum(axis=1)
    order = np.argsort(-(w - out), axis=1, kind="stable")
    rank = np.argsort(order, axis=1, kind="stable")
    out += rank < short[:, None]
    return out


def _weights(acc: Accessor) -> bool:
    acc.array = exact_weights(acc.values(), 65535).astype(np.uint16)
    acc.component_type, acc.normalized = UNSIGNED_SHORT, True
    return False  # core glTF: no extension needed


def quantise_meshes(doc: Document) -> None:
    """See the module docstring; declares KHR_mesh_quantization when it stored any data so."""
    used = False
    for mesh in doc.json.get("meshes", []):
        for prim in mesh.get("primitives", []):
            attrs = prim.get("attributes", {})
            if acc := _floats(attrs.get("POSITION")):
                acc.array = (np.round(acc.values() / POSITION_GRID) * POSITION_GRID).astype(np.float32)
            if acc := _floats(attrs.get("NORMAL")):
                used |= _signed(acc, 127, np.int8, BYTE)
            if acc := _floats(attrs.get("TEXCOORD_0")):
                used |= _uv(acc)
            if acc := _floats(attrs.get("WEIGHTS_0")):
                used |= _weights(acc)
            joints = attrs.get("JOINTS_0")
            if isinstance(joints, Accessor) and joints.count and joints.stored.max() < 256:
                joints.array, joints.component_type = joints.stored.astype(np.uint8), UNSIGNED_BYTE
            for target in prim.get("targets") or []:
                if acc := _floats(target.get("POSITION")):
                    used |= _signed(acc, 32767, np.int16, SHORT)
                if acc := _floats(target.get("NORMAL")):
                    used |= _signed(acc, 127, np.int8, BYTE)
    if used:
        for key in ("extensionsUsed", "extensionsRequired"):
            names = doc.json.setdefault(key, [])
            if EXTENSION not in names:
                names.append(EXTENSION)
