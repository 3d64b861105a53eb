"""The suit's sleeve cuffs, moved from over the wrist joint to the forearm, where nothing bends.

MakeHuman's `helper-tights` ends 1.7-2.6 cm past the wrist joint, on the heel of the hand, and its last
band of quads spans 4 cm across the joint with no edge loop in it: a straight chord over a joint that
bends and rolls. Posed, the skin under it bulged through and the cuff edge zigzagged. `trim_cuffs`
drops that band and lays the new edge (the next loop up the arm) on a plane across the forearm
`CUFF_BEFORE_WRIST` before the joint, each vertex at least `CUFF_CLEARANCE` above the skin.
"""

from __future__ import annotations

import numpy as np

from ..skeleton import Skeleton
from .geometry import boundary_vertices, closest_points, vertex_normals
from .obj import ObjMesh

CUFF_BEFORE_WRIST = 0.025  # metres from the wrist joint towards the elbow (skin there: ~0.1 hand weight)
CUFF_CLEARANCE = 0.004  # metres of suit above the skin at the cuff edge, at least
WRISTS = (("lowerarm_l", "hand_l"), ("lowerarm_r", "hand_r"))
NEAR_WRIST = 0.12  # metres: open suit edges this close to a wrist joint are its cuff


def trim_cuffs(mesh: ObjMesh, positions: np.ndarray, suit_group: str, skin_groups: tuple[str, ...],
               skeleton: Skeleton) -> tuple[ObjMesh, np.ndarray]:
    """(mesh without each sleeve's last band of faces, positions with the new cuff edges placed).

    `positions` (N, 3) are metres in the skeleton frame; only suit vertices move.
    """
    quads = mesh.face_vertices[suit_group]
    edge = boundary_vertices(mesh.faces((suit_group,))[0])
    _, world = skeleton.rest_world()
    skin_tris, _ = mesh.faces(skin_groups)
    skin_normals = vertex_normals(positions, skin_tris)
    keep = np.ones(len(quads), dtype=bool)
    out = positions.copy()
    for elbow_name, wrist_name in WRISTS:
        wrist, elbow = world[skeleton.index(wrist_name)], world[skeleton.index(elbow_name)]
        cuff = edge[np.linalg.norm(positions[edge] - wrist, axis=1) < NEAR_WRIST]
        if len(cuff) == 0:
            raise ValueError(f"the suit has no open edge near {wrist_name}")
        band = np.isin(quads, cuff).any(axis=1)
        keep &= ~band
        ring = np.setdiff1d(quads[band], cuff)  # the next loop up the arm: the new edge
        axis = (wrist - elbow) / np.linalg.norm(wrist - elbow)
        along = (positions[ring] - wrist) @ axis
        slid = positions[ring] + np.outer(-CUFF_BEFORE_WRIST - along, axis)
        tri, bary, _ = closest_points(positions, skin_tris, slid)
        corners = skin_tris[tri]
        on_skin = np.einsum("qc,qci->qi", bary, positions[corners])
        normal = np.einsum("qc,qci->qi", bary, skin_normals[corners])
        normal /= np.linalg.norm(normal, axis=1, keepdims=True)
        clearance = np.maximum(np.einsum("qi,qi->q", slid - on_skin, normal), CUFF_CLEARANCE)
        out[ring] = on_skin + clearance[:, None] * normal
    faces = {**mesh.face_vertices, suit_group: quads[keep]}
    uvs = {**mesh.face_uvs, suit_group: mesh.face_uvs[suit_group][keep]}
    return ObjMesh(mesh.positions, mesh.uvs, faces, uvs), out
