"""The avatar as pages download it: assets/avatar/avatar.web.glb, a pure function of avatar.glb.

The same model, its mesh data quantised (converter/gltf/passes/quantise_mesh.py, KHR_mesh_quantization)
and every view compressed (EXT_meshopt_compression): about a fifth of the bytes on the wire with
gzip/brotli. Joints, skin, morph target names and materials are those of avatar.glb; values differ by
the quantisation steps only. Python code (realisation, Blender, tests) reads avatar.glb.
"""

from __future__ import annotations

from ..gltf import detach, glb, read_glb
from ..gltf.passes import meshopt_compress, quantise_meshes


def web_avatar_glb(avatar: bytes) -> bytes:
    """avatar.glb bytes -> the web avatar's bytes (the same input always gives the same bytes)."""
    doc = detach(read_glb(avatar))
    quantise_meshes(doc)
    meshopt_compress(doc)
    return glb(doc)
