"""converter/gltf/passes/vertex_cache.py: the same triangles, corners in the same order, in an order
whose simulated software-WebGL vertex cache runs the vertex shader fewer times."""

from __future__ import annotations

import numpy as np
from test_gltf_pass_split_still import _grid

from converter.gltf import ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER, Document, glb, read_glb
from converter.gltf.accessors import read_accessor
from converter.gltf.passes import order_for_vertex_cache
from converter.gltf.passes.vertex_cache import cache_order, simulated_runs


def test_simulated_cache_counts_runs_of_four_lanes():
    # a run at a miss computes that entry and the next three of the index stream, hit or not
    assert simulated_runs([0, 1, 2, 3, 2, 1]) == 1  # 3 came in the first run's 4th lane
    assert simulated_runs([0, 1, 2, 0, 2, 3]) == 2  # that lane went to 0 again: 3 runs anew
    assert simulated_runs([0, 1, 2, 3, 4, 5]) == 2
    assert simulated_runs([0, 64, 1]) == 2  # 0 and 64 share an entry (direct-mapped): the first keeps it
    # ... and each batch of triangles starts with an empty cache
    assert simulated_runs([0, 1, 2] * 4, batch=2) == 2


def test_order_draws_the_same_triangles_with_fewer_runs():
    pos, tris = _grid(40)
    rng = np.random.default_rng(3)
    shuffled = tris[rng.permutation(len(tris))]
    order = cache_order(shuffled)
    assert sorted(order.tolist()) == list(range(len(shuffled)))
    assert simulated_runs(shuffled[order]) < 0.6 * simulated_runs(shuffled)
    # on a mesh already in a good order (rows of quads) it still does no worse
    assert simulated_runs(tris[cache_order(tris)]) <= simulated_runs(tris)


def test_pass_reorders_only_the_indices():
    pos, tris = _grid(12)
    doc = Document()
    prim = {"attributes": {"POSITION": doc.accessor(pos, bounds=True, target=ARRAY_BUFFER)},
            "indices": doc.accessor(tris[::-1].ravel(), target=ELEMENT_ARRAY_BUFFER)}
    doc.json.update(meshes=[{"primitives": [prim]}], nodes=[{"mesh": 0}], scenes=[{"nodes": [0]}], scene=0)
    order_for_vertex_cache(doc)
    back = read_glb(glb(doc))
    np.testing.assert_array_equal(read_accessor(back, 0), pos)
    out = read_accessor(back, 1).reshape(-1, 3)
    assert out.dtype == np.uint16
    assert sorted(map(tuple, out.tolist())) == sorted(map(tuple, tris.tolist()))  # corners in their order
    assert simulated_runs(out) < simulated_runs(tris[::-1])
