"""Pass: each primitive's triangles in the order a software rasteriser's vertex cache misses least.

Software WebGL (SwiftShader: headless Chromium, machines without a GPU) runs the vertex shader through
a small cache: each batch of `BATCH` triangles starts with it empty; it has `CACHE` entries, an index
`i` in entry `i % CACHE`; an index that misses runs the shader on it and on the next `SIMD - 1`
entries of the index stream, `SIMD` lanes at once, hit or not (src/Pipeline/VertexRoutine.cpp). A
skinned, morphed avatar's draw is mostly that shader. This pass orders each primitive's triangles
greedily, batch by batch, with that cache simulated: next, the triangle costing fewest runs (none
when its corners are cached) and bringing the most new vertices into lanes a run computes anyway.
The web avatar's body ran the shader 7,741 times in the OBJ's face order, 4,990 times in this one
(its suit 2,690 and 1,772 times).

Only the order of the triangles changes: each keeps its corners in their order and the vertices keep
their numbers and values (renumbering them by first use saves ~7% more runs, but costs the brotli'd
avatar ~50 kB: the vertex data lose the OBJ's order, which compresses well). The same triangles are
drawn, so depth-tested opaque surfaces make the same pixels.
"""

from __future__ import annotations

import numpy as np

from ..document import Accessor, Document

BATCH = 128  # triangles per batch (SwiftShader's MaxBatchSize); the cache is cleared between batches
CACHE = 64  # entries of its direct-mapped vertex cache (VertexCache::SIZE)
SIMD = 4  # vertices one vertex shader run computes (SIMD::Width)


def simulated_runs(indices: np.ndarray, batch: int = BATCH, cache: int = CACHE, simd: int = SIMD) -> int:
    """Vertex shader runs (each `simd` lanes) the cache above makes for a triangle list's indices."""
    idx = np.asarray(indices, dtype=np.int64).ravel()
    runs = 0
    for start in range(0, len(idx), 3 * batch):
        seg = idx[start:start + 3 * batch].tolist()
        tag = [-1] * cache
        for i, v in enumerate(seg):
            if tag[v % cache] != v:
                runs += 1
                for u in reversed(seg[i:i + simd]):  # written in reverse: the first one stays
                    tag[u % cache] = u
    return runs


def _adjacency(tris: np.ndarray, vertex_count: int) -> np.ndarray:
    """(V, max degree) triangles of each vertex, padded with -1."""
    flat = tris.ravel()
    order = np.argsort(flat, kind="stable")
    counts = np.bincount(flat, minlength=vertex_count)
    adj = np.full((vertex_count, max(int(counts.max()), 1)), -1, dtype=np.int64)
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    rank = np.arange(len(flat)) - np.repeat(starts, counts)
    adj[flat[order], rank] = order // 3
    return adj


def cache_order(tris: np.ndarray, batch: int = BATCH, cache: int = CACHE, simd: int = SIMD) -> np.ndarray:
    """The order (T,) to draw a (T, 3) triangle list in (see the module docstring)."""
    tris = np.asarray(tris, dtype=np.int64)
    count = len(tris)
    if not count:
        return np.zeros(0, dtype=np.int64)
    adj = _adjacency(tris, int(tris.max()) + 1)
    tag = np.full(cache, -1, dtype=np.int64)  # the vertex each cache entry holds
    done = np.zeros(count, dtype=bool)
    order = np.empty(count, dtype=np.int64)
    seed, pending, group = 0, 0, []  # lanes of the last run not yet reached, the vertices it ran
    for step in range(count):
        if step % batch == 0:
            tag[:], pending, group = -1, 0, []
        held = tag[tag >= 0]
        cand = np.unique(adj[held].ravel()) if len(held) else np.zeros(0, np.int64)
        cand = cand[cand >= 0]
        cand = cand[~done[cand]]
        if not len(cand):  # nothing touches the cache: the lowest triangle not drawn yet
            while done[seed]:
                seed += 1
            cand = np.array([seed])
        corners = tris[cand]
        cached = tag[corners % cache] == corners
        runs = np.zeros(len(cand), dtype=np.int64)
        lanes = np.full(len(cand), pending)
        gained = np.zeros(len(cand), dtype=np.int64)  # new vertices computed in lanes run anyway
        for k in range(3):
            covered = lanes > 0
            gained += covered & ~cached[:, k]
            miss = ~covered & ~cached[:, k]
            runs += miss
            lanes = np.where(covered, lanes - 1, np.where(miss, simd - 1, 0))
        score = runs * (2 * simd) - gained
        t = int(cand[int(np.argmin(score))])  # ties: the lowest triangle index (cand is sorted)
        done[t] = True
        order[step] = t
        for v in tris[t].tolist():
            slot = v % cache
            if pending > 0:  # a lane of the last run: cached unless an earlier lane took its slot
                pending -= 1
                if next((g for g in group if g % cache == slot), v) == v:
                    tag[slot] = v
                    group.append(v)
                    continue
            if tag[slot] != v:
                tag[slot], pending, group = v, simd - 1, [v]
    return order


def order_for_vertex_cache(doc: Document) -> None:
    """Reorder the triangles of every triangle-list primitive whose indices were added in memory."""
    for mesh in doc.json.get("meshes", []):
        for prim in mesh.get("primitives", []):
            indices = prim.get("indices")
            if prim.get("mode", 4) != 4 or not isinstance(indices, Accessor) or not indices.count:
                continue
            tris = indices.stored.reshape(-1, 3)
            indices.array = tris[cache_order(tris)].reshape(-1, 1)
