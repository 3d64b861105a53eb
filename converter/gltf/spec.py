"""Numbers glTF 2.0 defines: component types, accessor types, bufferView targets, GLB chunk tags."""

from __future__ import annotations

import numpy as np

COMPONENT_DTYPES: dict[int, np.dtype] = {
    5120: np.dtype(np.int8), 5121: np.dtype(np.uint8), 5122: np.dtype(np.int16),
    5123: np.dtype(np.uint16), 5125: np.dtype(np.uint32), 5126: np.dtype(np.float32),
}
BYTE = 5120
UNSIGNED_BYTE = 5121
SHORT = 5122
UNSIGNED_SHORT = 5123
UNSIGNED_INT = 5125
FLOAT = 5126
TYPE_WIDTHS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
# Largest value of each integer component type: a normalized integer means value / this (signed ones
# clamped at -1; glTF 2.0 section 3.11).
NORMALIZED_MAX = {5120: 127.0, 5121: 255.0, 5122: 32767.0, 5123: 65535.0}

ARRAY_BUFFER = 34962  # bufferView targets
ELEMENT_ARRAY_BUFFER = 34963

GLB_MAGIC = b"glTF"
JSON_CHUNK = 0x4E4F534A
BIN_CHUNK = 0x004E4942
