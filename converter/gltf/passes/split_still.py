"""Pass: the part of a morphed mesh that no morph target moves, drawn as a mesh without targets.

three.js's vertex shader runs the morph loop (every target, for position and normal) for every vertex
of a mesh with targets; an avatar's face targets move its face, yet its hands, neck and the back of its
head paid for all 52. glTF gives every primitive of a mesh the same targets, so the triangles whose
corners no target moves (no POSITION, NORMAL or TANGENT delta) leave for a new mesh with no targets, on
a new node beside the old one, with the same skin, material and parent: `<node>_still`. Their vertices
have the same values, and a morph adds exactly zero to them, so they are drawn where they were. A
primitive keeps its triangles when fewer than `min_vertices` would leave (a draw call of its own costs
more than it saves). The mesh with targets keeps its name, node and targets, over the vertices its
remaining triangles use.
"""

from __future__ import annotations

import numpy as np

from ..document import Accessor, Document

MIN_VERTICES = 256
TWIN_KEYS = ("translation", "rotation", "scale", "matrix", "skin")  # what the twin node copies


def _subset(prim: dict, keep_tris: np.ndarray, tris: np.ndarray, targets: bool) -> dict:
    """`prim` over the triangles `keep_tris` only, its vertices compacted (targets dropped unless asked)."""
    used = np.unique(tris[keep_tris])
    rank = np.full(int(tris.max()) + 1, -1, dtype=np.int64)
    rank[used] = np.arange(len(used))
    indices: Accessor = prim["indices"]
    out = {k: v for k, v in prim.items() if k not in ("attributes", "indices", "targets", "extensions")}
    out["attributes"] = {k: _rows(a, used) for k, a in prim["attributes"].items()}
    out["indices"] = Accessor(rank[tris[keep_tris]].reshape(-1, 1).astype(indices.stored.dtype),
                              indices.component_type, indices.type, target=indices.target)
    if targets and prim.get("targets"):
        out["targets"] = [{k: _rows(a, used) for k, a in t.items()} for t in prim["targets"]]
    return out


def _rows(acc: Accessor, rows: np.ndarray) -> Accessor:
    return Accessor(acc.array[rows], acc.component_type, acc.type, normalized=acc.normalized,
                    bounds=acc.bounds, target=acc.target, sparse=acc.sparse, codec=acc.codec)


def _moved(prim: dict, count: int) -> np.ndarray:
    moved = np.zeros(count, dtype=bool)
    for target in prim["targets"]:
        for acc in target.values():
            moved |= np.any(acc.stored != 0, axis=1)
    return moved


def _splittable(prim: dict) -> bool:
    accs = [prim.get("indices"), *prim.get("attributes", {}).values()]
    accs += [a for t in prim.get("targets") or [] for a in t.values()]
    return (prim.get("mode", 4) == 4 and bool(prim.get("targets"))
            and all(isinstance(a, Accessor) for a in accs))


def split_still(doc: Document, min_vertices: int = MIN_VERTICES) -> None:
    """See the module docstring: edits `doc` in place (meshes and nodes appended, accessors replaced)."""
    js = doc.json
    meshes, nodes = js.get("meshes", []), js.get("nodes", [])
    for m in range(len(meshes)):
        mesh = meshes[m]
        kept, still = [], []
        for prim in mesh["primitives"]:
            if not _splittable(prim):
                kept.append(prim)
                continue
            tris = prim["indices"].stored.reshape(-1, 3).astype(np.int64)
            count = prim["attributes"]["POSITION"].count
            moved = _moved(prim, count)
            still_tris = ~moved[tris].any(axis=1)
            if len(np.unique(tris[still_tris])) < min_vertices:
                kept.append(prim)
                continue
            kept.append(_subset(prim, ~still_tris, tris, targets=True))
            still.append(_subset(prim, still_tris, tris, targets=False))
        if not still:
            continue
        old = [a for p in mesh["primitives"] for a in _accessors(p)]
        mesh["primitives"] = kept
        meshes.append({"name": f"{mesh.get('name', m)}_still", "primitives": still})
        for n in range(len(nodes)):
            node = nodes[n]
            if node.get("mesh") != m:
                continue
            twin = {k: v for k, v in node.items() if k in TWIN_KEYS}
            nodes.append({"name": f"{node.get('name', n)}_still", **twin, "mesh": len(meshes) - 1})
            _place_beside(js, n, len(nodes) - 1)
        new = [a for p in kept + still for a in _accessors(p) if not any(a is b for b in old)]
        anchor = old[-1]
        for acc in new:  # written where the old data were, in primitive order
            doc.insert_after(anchor, acc)
            anchor = acc
        doc.drop_unreferenced(old)


def _accessors(prim: dict) -> list[Accessor]:
    out = [prim["indices"], *prim["attributes"].values()] if isinstance(prim.get("indices"), Accessor) else []
    out += [a for t in prim.get("targets") or [] for a in t.values()]
    return [a for a in out if isinstance(a, Accessor)]


def _place_beside(js: dict, node: int, twin: int) -> None:
    """`twin` under the same parent as `node`, or in the same scenes when `node` is a root."""
    for parent in js.get("nodes", []):
        if node in parent.get("children", []):
            parent["children"].append(twin)
    for scene in js.get("scenes", []):
        if node in scene.get("nodes", []):
            scene["nodes"].append(twin)
