"""A small deterministic GLB assembler on pygltflib: typed arrays in, accessors/bufferViews out."""

from __future__ import annotations

import numpy as np
import pygltflib as gl

_COMPONENT = {
    np.dtype(np.float32): gl.FLOAT, np.dtype(np.uint32): gl.UNSIGNED_INT,
    np.dtype(np.uint16): gl.UNSIGNED_SHORT, np.dtype(np.uint8): gl.UNSIGNED_BYTE,
}
_TYPE = {1: gl.SCALAR, 2: gl.VEC2, 3: gl.VEC3, 4: gl.VEC4, 16: gl.MAT4}


class GlbBuilder:
    """Collects binary data (4-byte aligned) and accessors for one GLTF2 document."""

    def __init__(self, gltf: gl.GLTF2) -> None:
        self.gltf = gltf
        self._chunks: list[bytes] = []
        self._length = 0

    def _view(self, data: bytes, target: int | None) -> int:
        pad = (-self._length) % 4
        if pad:
            self._chunks.append(b"\0" * pad)
            self._length += pad
        self.gltf.bufferViews.append(
            gl.BufferView(buffer=0, byteOffset=self._length, byteLength=len(data), target=target)
        )
        self._chunks.append(data)
        self._length += len(data)
        return len(self.gltf.bufferViews) - 1

    def accessor(
        self, array: np.ndarray, target: int | None = None, min_max: bool = False, normalized: bool = False
    ) -> int:
        """An accessor over a (N,) or (N, k) array (dtype picks the component type)."""
        a = np.ascontiguousarray(array)
        n = a.shape[0]
        width = 1 if a.ndim == 1 else a.shape[1]
        view = self._view(a.tobytes(), target)
        acc = gl.Accessor(
            bufferView=view, componentType=_COMPONENT[a.dtype], count=n, type=_TYPE[width],
            normalized=True if normalized else None,
        )
        if min_max:
            acc.min, acc.max = _min_max(a.reshape(n, width))
        self.gltf.accessors.append(acc)
        return len(self.gltf.accessors) - 1

    def sparse_vec3(self, count: int, indices: np.ndarray, values: np.ndarray, min_max: bool = False) -> int:
        """A VEC3 float accessor of `count` zeros with `values` at `indices` (no bufferView at all when
        nothing is set: glTF defines such an accessor as all zeros)."""
        indices = np.asarray(indices)
        values = np.asarray(values, dtype=np.float32).reshape(-1, 3)
        acc = gl.Accessor(componentType=gl.FLOAT, count=count, type=gl.VEC3, byteOffset=None)
        if len(indices):
            itype = np.uint16 if count <= 65535 else np.uint32
            iview = self._view(np.ascontiguousarray(indices, dtype=itype).tobytes(), None)
            vview = self._view(np.ascontiguousarray(values).tobytes(), None)
            acc.sparse = gl.Sparse(
                count=len(indices),
                indices=gl.AccessorSparseIndices(bufferView=iview, componentType=_COMPONENT[np.dtype(itype)]),
                values=gl.AccessorSparseValues(bufferView=vview),
            )
        if min_max:
            # Over the dense array: the zeros count too.
            zeros = np.zeros((1 if len(indices) < count else 0, 3), dtype=np.float32)
            acc.min, acc.max = _min_max(np.concatenate([zeros, values]))
        self.gltf.accessors.append(acc)
        return len(self.gltf.accessors) - 1

    def image_png(self, png: bytes) -> int:
        view = self._view(png, None)
        self.gltf.images.append(gl.Image(bufferView=view, mimeType="image/png"))
        return len(self.gltf.images) - 1

    def glb(self) -> bytes:
        blob = b"".join(self._chunks)
        blob += b"\0" * ((-len(blob)) % 4)
        self.gltf.buffers = [gl.Buffer(byteLength=len(blob))]
        self.gltf.set_binary_blob(blob)
        return b"".join(self.gltf.save_to_bytes())


def _min_max(a: np.ndarray) -> tuple[list, list]:
    if np.issubdtype(a.dtype, np.floating):
        return [float(x) for x in a.min(axis=0)], [float(x) for x in a.max(axis=0)]
    return [int(x) for x in a.min(axis=0)], [int(x) for x in a.max(axis=0)]
