"""The project's one glTF 2.0 implementation, in the style of glTF-Transform: a small document model
(converter/gltf/document.py), one reader (read.py), one writer (write.py) and small passes over a
document (passes/), each in its own file. The avatar builder (converter/avatar/glb.py) and the
animation writer (converter/writers/glb.py) build documents and run passes; everything that reads
glTF in Python reads it here. Pure computation: numpy only, no files but the ones asked for.
"""

from __future__ import annotations

from .accessors import accessor_values, read_accessor
from .detach import detach
from .document import Accessor, Document, GltfError, Image
from .read import check_structure, read_glb, read_gltf
from .spec import ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER
from .write import glb, gltf_text, pack

__all__ = [
    "ARRAY_BUFFER", "ELEMENT_ARRAY_BUFFER", "Accessor", "Document", "GltfError", "Image", "accessor_values",
    "check_structure", "detach", "glb", "gltf_text", "pack", "read_accessor", "read_glb", "read_gltf",
]
