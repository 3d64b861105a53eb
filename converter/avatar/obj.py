"""Wavefront OBJ reading for the MakeHuman base mesh: positions, UVs and faces by group."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True, eq=False)
class ObjMesh:
    positions: np.ndarray  # (N, 3) float64, file units
    uvs: np.ndarray  # (M, 2) float64
    # group name -> (F, k) 0-based vertex / uv indices of its k-gons (k = 3 or 4)
    face_vertices: dict[str, np.ndarray] = field(default_factory=dict)
    face_uvs: dict[str, np.ndarray] = field(default_factory=dict)

    def faces(self, groups: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
        """Triangles (T, 3) of vertex and of uv indices of some groups, in file order.

        Quads (a, b, c, d) become (a, b, c) and (a, c, d): the same split Blender's OBJ importer
        and three.js make, so the shading matches the source.
        """
        missing = [g for g in groups if g not in self.face_vertices]
        if missing:
            raise ValueError(f"OBJ has no face group(s) {missing}")
        tv = [_triangulate(self.face_vertices[g]) for g in groups]
        tu = [_triangulate(self.face_uvs[g]) for g in groups]
        return np.concatenate(tv), np.concatenate(tu)


def _triangulate(polys: np.ndarray) -> np.ndarray:
    if polys.shape[1] == 3:
        return polys
    if polys.shape[1] != 4:
        raise ValueError(f"only triangles and quads are supported, got {polys.shape[1]}-gons")
    return np.concatenate([polys[:, [0, 1, 2]], polys[:, [0, 2, 3]]], axis=1).reshape(-1, 3)


def read_obj(text: str) -> ObjMesh:
    """Parse `v`, `vt`, `g` and `f v/vt ...` lines (what the MakeHuman base mesh uses)."""
    positions: list[list[float]] = []
    uvs: list[list[float]] = []
    faces: dict[str, list[list[tuple[int, int]]]] = {}
    group = "default"
    for number, line in enumerate(text.splitlines(), start=1):
        parts = line.split()
        if not parts:
            continue
        tag = parts[0]
        try:
            if tag == "v":
                positions.append([float(x) for x in parts[1:4]])
            elif tag == "vt":
                uvs.append([float(x) for x in parts[1:3]])
            elif tag == "g":
                group = parts[1] if len(parts) > 1 else "default"
            elif tag == "f":
                corners = [c.split("/") for c in parts[1:]]
                faces.setdefault(group, []).append([(int(c[0]) - 1, int(c[1]) - 1) for c in corners])
        except (ValueError, IndexError) as exc:
            raise ValueError(f"OBJ line {number}: cannot read {line.strip()!r} ({exc})") from None
    face_vertices: dict[str, np.ndarray] = {}
    face_uvs: dict[str, np.ndarray] = {}
    for name, polys in faces.items():
        sizes = {len(p) for p in polys}
        if len(sizes) != 1:
            raise ValueError(f"OBJ group {name!r} mixes polygon sizes {sorted(sizes)}")
        arr = np.array(polys, dtype=np.int64)  # (F, k, 2)
        face_vertices[name], face_uvs[name] = arr[..., 0], arr[..., 1]
    return ObjMesh(np.array(positions, dtype=np.float64), np.array(uvs, dtype=np.float64),
                   face_vertices, face_uvs)
