"""Passes over a `Document`, one per file, each edits the document in place and does nothing else:

- `prune_still.prune_still_channels`: no channel for a node that stays at rest, one key for a still one.
- `quantise.quantise_rotations` / `quantise_weights`: animation outputs as normalized integers.
- `sparse.sparse_morph_targets`: morph target deltas stored as sparse accessors.
- `quantise_mesh.quantise_meshes`: mesh data as small integers (KHR_mesh_quantization).
- `meshopt.meshopt_compress`: added data compressed with EXT_meshopt_compression when written.
- `split_still.split_still`: the triangles no morph target moves as a mesh without targets.
- `vertex_cache.order_for_vertex_cache`: triangles and vertices in the order software WebGL shades fewest.

They only touch data added in memory (`Accessor` objects); what a read file holds stays as it is.
"""

from __future__ import annotations

from .meshopt import meshopt_compress
from .prune_still import prune_still_channels
from .quantise import quantise_rotations, quantise_weights
from .quantise_mesh import quantise_meshes
from .sparse import sparse_morph_targets
from .split_still import split_still
from .vertex_cache import order_for_vertex_cache

__all__ = ["meshopt_compress", "order_for_vertex_cache", "prune_still_channels", "quantise_meshes",
           "quantise_rotations", "quantise_weights", "sparse_morph_targets", "split_still"]
