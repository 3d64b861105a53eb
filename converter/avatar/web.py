"""The avatar as pages download it: assets/avatar/avatar.web.glb, a pure function of avatar.glb.

The same model made cheaper to draw and to download:
- the body's triangles that no face target moves (hands, neck, back of the head) as a mesh without
  morph targets, node `Body_still` beside `Body` (converter/gltf/passes/split_still.py);
- every primitive's triangles and vertices in the order software WebGL shades fewest
  (converter/gltf/passes/vertex_cache.py);
- its mesh data quantised (converter/gltf/passes/quantise_mesh.py, KHR_mesh_quantization) and every
  view compressed (EXT_meshopt_compression): about a fifth of the bytes on the wire with gzip/brotli.
Joints, skin, morph target names and materials are those of avatar.glb, every triangle is drawn with
the same vertex values within the quantisation steps. Python code (realisation, Blender, tests) reads
avatar.glb.
"""

from __future__ import annotations

from ..gltf import detach, glb, read_glb
from ..gltf.passes import meshopt_compress, order_for_vertex_cache, quantise_meshes, split_still


def web_avatar_glb(avatar: bytes, draw_passes: bool = True) -> bytes:
    """avatar.glb bytes -> the web avatar's bytes (the same input always gives the same bytes).

    `draw_passes=False`: without the two passes that only make it cheaper to draw (the web avatar as
    it was before them; tests/test_web_avatar_draw.py compares the two in the browser)."""
    doc = detach(read_glb(avatar))
    if draw_passes:
        split_still(doc)
        order_for_vertex_cache(doc)
    quantise_meshes(doc)
    meshopt_compress(doc)
    return glb(doc)
