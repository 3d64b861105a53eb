"""Mesh geometry helpers (pure numpy/scipy): normals, UV-seam vertex splitting, hidden-face culling."""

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
