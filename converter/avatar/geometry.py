"""Mesh geometry helpers (pure numpy/scipy): normals, UV-seam vertex splitting, hidden-face culling,
closest points on a triangle surface."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree


def vertex_normals(positions: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Area-weighted unit vertex normals (N, 3); vertices no triangle uses get +Z."""
    p = np.asarray(positions, dtype=np.float64)
    a, b, c = (p[triangles[:, k]] for k in range(3))
    face = np.cross(b - a, c - a)  # length = 2 x area, so the sum is area-weighted
    acc = np.zeros_like(p)
    for k in range(3):
        np.add.at(acc, triangles[:, k], face)
    length = np.linalg.norm(acc, axis=1, keepdims=True)
    return np.where(length > 1e-20, acc / np.maximum(length, 1e-20), [0.0, 0.0, 1.0])


def split_vertices(
    tri_vertices: np.ndarray, tri_uvs: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One output vertex per distinct (position, uv) corner pair, as glTF needs.

    Returns (source vertex (V,), source uv (V,), triangles (T, 3) into the output vertices), output
    vertices sorted by (position index, uv index) so the result does not depend on face order.
    """
    pairs = np.stack([tri_vertices.ravel(), tri_uvs.ravel()], axis=1)
    unique, inverse = np.unique(pairs, axis=0, return_inverse=True)
    return unique[:, 0], unique[:, 1], inverse.reshape(-1, 3)


def boundary_vertices(triangles: np.ndarray) -> np.ndarray:
    """Vertices on an open edge (an edge only one triangle uses)."""
    edges = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    edges = np.sort(edges, axis=1)
    unique, counts = np.unique(edges, axis=0, return_counts=True)
    return np.unique(unique[counts == 1])


def hidden_triangles(
    positions: np.ndarray,
    inner: np.ndarray,
    outer: np.ndarray,
    max_gap: float,
    margin: float,
) -> np.ndarray:
    """Mask over `inner` triangles that lie under the `outer` surface (e.g. skin under a suit).

    A vertex is hidden when the nearest outer vertex is within `max_gap`, the vertex is behind it
    (against the outer normal; up to a quarter gap in front still counts, as such skin would poke
    through), and the outer surface's open edges are farther than `margin`, so skin
    stays where the suit ends (wrists, neck, ankles) and no gap opens there. A triangle is hidden when
    all three of its vertices are; drawing hidden skin would only poke through the suit when skinned.
    """
    p = np.asarray(positions, dtype=np.float64)
    inner_v = np.unique(inner)
    outer_v = np.unique(outer)
    normals = vertex_normals(p, outer)
    dist, nearest = cKDTree(p[outer_v]).query(p[inner_v])
    near = outer_v[nearest]
    behind = np.einsum("ij,ij->i", p[inner_v] - p[near], normals[near]) < 0.25 * max_gap
    edge = boundary_vertices(outer)
    edge_dist, _ = cKDTree(p[edge]).query(p[inner_v])
    hidden_v = np.zeros(len(p), dtype=bool)
    hidden_v[inner_v] = (dist < max_gap) & behind & (edge_dist > margin)
    return hidden_v[inner].all(axis=1)


def _closest_on_segments(q: np.ndarray, a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Parameter t in [0, 1] of the point of each segment a-b closest to q, and its squared distance."""
    ab = b - a
    length2 = np.maximum(np.einsum("...i,...i->...", ab, ab), 1e-30)
    t = np.clip(np.einsum("...i,...i->...", q - a, ab) / length2, 0.0, 1.0)
    d = q - (a + t[..., None] * ab)
    return t, np.einsum("...i,...i->...", d, d)


def closest_points(
    positions: np.ndarray, triangles: np.ndarray, queries: np.ndarray, candidates: int = 32
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The point of a triangle surface closest to each query point.

    Returns (triangle index (Q,), barycentric coordinates (Q, 3) in that triangle, distance (Q,)).
    Each query tries the `candidates` triangles with the nearest centroids, enough on a mesh of
    even triangles (a body) whose queries lie within a few triangle sizes of it (a suit on it).
    """
    p = np.asarray(positions, dtype=np.float64)
    q = np.asarray(queries, dtype=np.float64)
    tris = np.asarray(triangles)
    k = min(candidates, len(tris))
    _, cand = cKDTree(p[tris].mean(axis=1)).query(q, k=k)
    cand = cand.reshape(len(q), k)
    a, b, c = (p[tris[cand, i]] for i in range(3))  # (Q, k, 3) each
    qq = q[:, None, :]
    # Inside the triangle: the projection onto its plane, if its barycentric coordinates are >= 0.
    e0, e1, e2 = b - a, c - a, qq - a
    d00, d01, d11 = (np.einsum("...i,...i->...", x, y) for x, y in ((e0, e0), (e0, e1), (e1, e1)))
    d20, d21 = np.einsum("...i,...i->...", e2, e0), np.einsum("...i,...i->...", e2, e1)
    den = np.where(np.abs(d00 * d11 - d01 * d01) > 1e-30, d00 * d11 - d01 * d01, 1e-30)
    v = (d11 * d20 - d01 * d21) / den
    w = (d00 * d21 - d01 * d20) / den
    bary = np.stack([1.0 - v - w, v, w], axis=-1)
    inside = np.all(bary >= 0.0, axis=-1)
    proj = a + v[..., None] * e0 + w[..., None] * e1
    best_d = np.where(inside, np.einsum("...i,...i->...", qq - proj, qq - proj), np.inf)
    # Outside: the closest point of the nearest edge.
    for i, j in ((0, 1), (1, 2), (2, 0)):
        corners = (a, b, c)
        t, d = _closest_on_segments(qq, corners[i], corners[j])
        better = d < best_d
        edge_bary = np.zeros_like(bary)
        edge_bary[..., i] = 1.0 - t
        edge_bary[..., j] = t
        bary = np.where(better[..., None], edge_bary, bary)
        best_d = np.where(better, d, best_d)
    pick = np.argmin(best_d, axis=1)
    rows = np.arange(len(q))
    return cand[rows, pick], bary[rows, pick], np.sqrt(best_d[rows, pick])
