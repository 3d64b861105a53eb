"""Pass: compress the document's added data with EXT_meshopt_compression (three.js decodes it with
MeshoptDecoder; the file then requires the extension).

Vertex attributes, morph targets, sparse values, skins and animation data use mode ATTRIBUTES; index
buffers and sparse indices mode INDICES (converter/gltf/meshopt.py). A view is stored as it is where
the codec cannot take it (an element size that is not a multiple of 4, 1-byte indices) or where the
code would not be smaller. No filters: values decode to exactly the bytes written.
"""

from __future__ import annotations

import numpy as np

from .. import meshopt
from ..document import Document


class MeshoptCodec:
    """The `ViewCodec` of EXT_meshopt_compression."""

    extension = meshopt.EXTENSION

    def encode(self, elements: np.ndarray, indices: bool) -> tuple[bytes, dict] | None:
        count, size = elements.shape
        try:
            if indices:
                if size not in (2, 4):
                    return None
                data = meshopt.encode_indices(elements.view(np.uint16 if size == 2 else np.uint32).ravel())
                mode = "INDICES"
            else:
                if size % 4 or size > 256:
                    return None
                data = meshopt.encode_attributes(elements)
                mode = "ATTRIBUTES"
        except meshopt.MeshoptError:  # e.g. indices that jump by 2^30 or more
            return None
        if len(data) >= elements.size:
            return None
        return data, {"byteStride": size, "mode": mode, "count": count}


MESHOPT = MeshoptCodec()


def meshopt_compress(doc: Document) -> None:
    """Mark every accessor added to `doc` for EXT_meshopt_compression (applied when written)."""
    for acc in doc.added_accessors():
        acc.codec = MESHOPT
