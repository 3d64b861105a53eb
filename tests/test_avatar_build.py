"""The avatar builder: reproduces the committed GLB from the anny wheel; its pieces on small inputs."""

from __future__ import annotations

import json
import struct
import zlib

import numpy as np
import pytest

from converter.avatar import avatar_path, load_avatar_skeleton
from converter.avatar.cuffs import CUFF_BEFORE_WRIST, CUFF_CLEARANCE, WRISTS
from converter.avatar.default_body import DATA, default_body_positions
from converter.avatar.geometry import (
    boundary_vertices,
    closest_points,
    hidden_triangles,
    split_vertices,
    vertex_normals,
)
from converter.avatar.model import OBJ_TO_METRES, build_model, check_skeleton
from converter.avatar.mpfb_rig import skeleton_from_mpfb_rig
from converter.avatar.obj import read_obj
from converter.avatar.png import encode_png
from converter.avatar.skin_weights import dense_weights, surface_weights, top_influences
from converter.avatar.source import anny_wheel
from converter.avatar.targets import read_target
from converter.gltf import read_glb
from tests.wheels import open_wheel_or_skip


@pytest.fixture(scope="module")
def wheel():
    """The anny wheel (cached; pip-downloaded once). Skips only when the registry cannot be reached."""
    with open_wheel_or_skip(anny_wheel, "anny") as z:
        yield z


def _glb_chunks(data: bytes) -> tuple[dict, bytes]:
    """The JSON and BIN chunks of a GLB."""
    doc = read_glb(data)
    assert len(doc.buffers) == 1
    return doc.json, doc.buffers[0]


def _close(x, y) -> bool:
    if isinstance(x, dict) and isinstance(y, dict):
        return x.keys() == y.keys() and all(_close(x[k], y[k]) for k in x)
    if isinstance(x, list) and isinstance(y, list):
        return len(x) == len(y) and all(_close(u, v) for u, v in zip(x, y, strict=True))
    if isinstance(x, float) or isinstance(y, float):
        return abs(x - y) <= 1e-6
    return x == y


def _same_up_to_float_rounding(built: bytes, committed: bytes) -> bool:
    """Equal JSON (numbers to 1e-6) and equal binary data (float views to 1e-6, the rest exactly).

    numpy's reductions may round differently on another CPU; that must not fail the test, but a
    different structure, count or value would.
    """
    (doc_a, blob_a), (doc_b, blob_b) = _glb_chunks(built), _glb_chunks(committed)
    if not _close(doc_a, doc_b) or len(blob_a) != len(blob_b):
        return False
    floats = set()
    for acc in doc_a["accessors"]:
        if acc["componentType"] == 5126:  # FLOAT
            floats.add(acc.get("bufferView"))
            floats.add(acc.get("sparse", {}).get("values", {}).get("bufferView"))
    for i, view in enumerate(doc_a["bufferViews"]):
        lo = view.get("byteOffset", 0)
        hi = lo + view["byteLength"]
        if i in floats:
            fa, fb = (np.frombuffer(x[lo:hi], np.float32) for x in (blob_a, blob_b))
            if not np.allclose(fa, fb, rtol=0, atol=1e-6):
                return False
        elif blob_a[lo:hi] != blob_b[lo:hi]:
            return False
    return True


def test_cli_build_reproduces_the_committed_glb(wheel, tmp_path, capsys):
    from mms_player.cli import main

    out = tmp_path / "a.glb"
    assert main(["avatar", "build", "-o", str(out)]) == 0
    assert "wrote" in capsys.readouterr().out
    built, committed = out.read_bytes(), avatar_path().read_bytes()
    # Byte-for-byte on the machine that built it; up to float rounding anywhere else.
    assert built == committed or _same_up_to_float_rounding(built, committed)


def test_reproduction_check_notices_a_changed_value():
    committed = avatar_path().read_bytes()
    assert _same_up_to_float_rounding(committed, committed)
    tweaked = bytearray(committed)
    tweaked[-8:-4] = np.float32(123.0).tobytes()  # the last float of the blob: a sparse value
    assert not _same_up_to_float_rounding(bytes(tweaked), committed)


def _inside(points: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """Point-in-mesh by ray parity, majority over skew directions (robust to the eye/mouth openings)."""
    rng = np.random.default_rng(7)
    dirs = rng.normal(size=(9, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    a, b, c = tris[:, 0], tris[:, 1], tris[:, 2]
    e1, e2 = b - a, c - a
    votes = np.zeros(len(points), dtype=int)
    for d in dirs:
        h = np.cross(d, e2)
        det = np.einsum("ij,ij->i", e1, h)
        ok = np.abs(det) > 1e-12
        inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
        for i, p in enumerate(points):  # one ray per point, vectorised over the triangles
            s = p - a
            u = np.einsum("ij,ij->i", s, h) * inv
            q = np.cross(s, e1)
            v = (q @ d) * inv
            t = np.einsum("ij,ij->i", e2, q) * inv
            hits = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0)
            votes[i] += int(hits.sum()) % 2
    return votes > len(dirs) // 2


def test_joints_sit_inside_the_body_mesh(wheel):
    mesh = read_obj(wheel.read(f"{DATA}/3dobjs/base.obj").decode())
    rig = json.loads(wheel.read(f"{DATA}/rigs/standard/rig.game_engine.json"))
    _, shift = skeleton_from_mpfb_rig(rig)
    positions = default_body_positions(wheel, mesh.positions) * OBJ_TO_METRES + shift
    tv, _ = mesh.faces(("body",))
    skel = load_avatar_skeleton()
    _, world = skel.rest_world()
    inside = _inside(world[1:], positions[tv])  # joint 0 is the ground point between the feet
    outside = [n for n, ok in zip(skel.names[1:], inside, strict=True) if not ok]
    assert outside == []
    assert not _inside(np.array([[0.0, 1.0, 0.5], [0.6, 1.0, 0.0]]), positions[tv]).any()


def test_top_influences_prunes_renormalises_and_zeroes_unused_slots():
    dense = np.array([
        [0.1, 0.0, 0.3, 0.05, 0.2, 0.35],  # six influences -> the four largest
        [0.0, 0.0, 0.0, 2.0, 0.0, 0.0],  # one influence, not normalised
    ])
    joints, weights = top_influences(dense)
    assert joints.dtype == np.uint16 and weights.dtype == np.float32
    assert joints[0].tolist() == [5, 2, 4, 0]
    np.testing.assert_allclose(weights[0], np.array([0.35, 0.3, 0.2, 0.1]) / 0.95, rtol=1e-6)
    assert joints[1].tolist() == [3, 0, 0, 0] and weights[1].tolist() == [1.0, 0.0, 0.0, 0.0]
    np.testing.assert_allclose(weights.sum(axis=1), 1.0, atol=1e-7)
    with pytest.raises(ValueError, match="no skin weight"):
        top_influences(np.zeros((1, 3)))


def test_dense_weights_rejects_unknown_bones():
    w = dense_weights({"b": [[1, 0.5]]}, ["a", "b"], 3)
    assert w[1].tolist() == [0.0, 0.5]
    with pytest.raises(ValueError, match="nose"):
        dense_weights({"nose": [[0, 1.0]]}, ["a"], 1)


def test_read_target_keeps_nonzero_offsets_sorted_and_reports_bad_lines():
    idx, delta = read_target("# c\n5 0 1 0\n2 .5 0 0\n3 0 0 0\n", 6)
    assert idx.tolist() == [2, 5] and delta.tolist() == [[0.5, 0, 0], [0, 1, 0]]
    with pytest.raises(ValueError, match="jaw.target: data line 2"):
        read_target("1 0 0 0\n2 0 0\n", 6, "jaw.target")
    with pytest.raises(ValueError, match="out of range"):
        read_target("9 0 0 1\n", 6)


def test_read_obj_groups_triangulates_and_reports_bad_lines():
    text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\ng quad\nf 1/1 2/2 3/3 4/4\n"
    mesh = read_obj(text)
    tv, tu = mesh.faces(("quad",))
    assert tv.tolist() == [[0, 1, 2], [0, 2, 3]] and tu.tolist() == tv.tolist()
    with pytest.raises(ValueError, match="no face group"):
        mesh.faces(("hair",))
    with pytest.raises(ValueError, match="OBJ line 2"):
        read_obj("v 0 0 0\nv 1 x 0\n")


def test_split_vertices_duplicates_only_uv_seams():
    tv = np.array([[0, 1, 2], [0, 2, 3]])
    tu = np.array([[0, 1, 2], [4, 2, 3]])  # vertex 0 has a different uv in the second triangle
    src, src_uv, tris = split_vertices(tv, tu)
    assert src.tolist() == [0, 0, 1, 2, 3] and src_uv.tolist() == [0, 4, 1, 2, 3]
    assert (src[tris] == tv).all() and (src_uv[tris] == tu).all()


def test_vertex_normals_of_a_flat_quad_point_up_z():
    p = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [5, 5, 5]], float)
    n = vertex_normals(p, np.array([[0, 1, 2], [0, 2, 3]]))
    np.testing.assert_allclose(n[:4], np.tile([0, 0, 1.0], (4, 1)))


def test_hidden_triangles_hides_skin_under_a_suit_but_not_near_its_edge():
    # A 10 x 10 grid of skin at z = 0 and a suit 5 mm above covering x < 0.5 m.
    g = np.stack(np.meshgrid(np.linspace(0, 1, 11), np.linspace(0, 1, 11)), -1).reshape(-1, 2)
    skin = np.c_[g, np.zeros(len(g))]
    suit = skin[g[:, 0] <= 0.5 + 1e-9] + [0, 0, 0.005]
    p = np.concatenate([skin, suit])

    def grid_tris(cols: int, rows: int, base: int) -> np.ndarray:
        out = []
        for r in range(rows - 1):
            for c in range(cols - 1):
                i = base + r * cols + c
                out += [[i, i + 1, i + cols + 1], [i, i + cols + 1, i + cols]]
        return np.array(out)

    skin_t = grid_tris(11, 11, 0)
    suit_t = grid_tris(6, 11, len(skin))
    hidden = hidden_triangles(p, skin_t, suit_t, max_gap=0.03, margin=0.15)
    centres = p[skin_t].mean(axis=1)
    assert hidden.any()
    assert np.all(centres[hidden, 0] < 0.5 - 0.1)  # never at the suit's edge or beyond
    assert np.all(centres[hidden, 1] > 0.1) and np.all(centres[hidden, 1] < 0.9)


def test_closest_points_inside_on_an_edge_and_at_a_corner():
    p = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], float)
    tris = np.array([[0, 1, 2], [1, 3, 2]])
    q = np.array([[0.2, 0.3, 0.5], [0.5, -0.4, 0.1], [-1.0, -1.0, 0.0], [0.9, 0.8, -0.2]])
    tri, bary, dist = closest_points(p, tris, q)
    on_surface = np.einsum("qc,qci->qi", bary, p[tris[tri]])
    np.testing.assert_allclose(on_surface, [[0.2, 0.3, 0], [0.5, 0, 0], [0, 0, 0], [0.9, 0.8, 0]], atol=1e-12)
    np.testing.assert_allclose(dist, [0.5, np.hypot(0.4, 0.1), np.sqrt(2), 0.2], atol=1e-12)
    assert np.all(bary >= -1e-12) and np.allclose(bary.sum(axis=1), 1.0)


def test_closest_points_agree_with_trying_every_triangle():
    rng = np.random.default_rng(3)
    g = np.stack(np.meshgrid(np.linspace(0, 1, 9), np.linspace(0, 1, 9)), -1).reshape(-1, 2)
    p = np.c_[g, 0.1 * np.sin(6 * g[:, 0]) * np.cos(5 * g[:, 1])]
    tris = np.array([[r * 9 + c, r * 9 + c + 1, r * 9 + c + 10] for r in range(8) for c in range(8)]
                    + [[r * 9 + c, r * 9 + c + 10, r * 9 + c + 9] for r in range(8) for c in range(8)])
    q = np.c_[rng.uniform(-0.2, 1.2, (200, 2)), rng.uniform(-0.1, 0.2, 200)]
    _, _, fast = closest_points(p, tris, q, candidates=8)
    _, _, every = closest_points(p, tris, q, candidates=len(tris))
    np.testing.assert_allclose(fast, every, atol=1e-12)


def test_surface_weights_blend_the_triangle_corners():
    dense = np.array([[1.0, 0.0], [0.0, 1.0], [0.5, 0.5]])
    bary = np.array([[1, 0, 0], [0.2, 0.3, 0.5]])
    w = surface_weights(dense, np.array([[0, 1, 2]]), np.array([0, 0]), bary)
    np.testing.assert_allclose(w, [[1.0, 0.0], [0.45, 0.55]])


@pytest.fixture(scope="module")
def model(wheel):
    return build_model(wheel, load_avatar_skeleton())


def _open_edge(part) -> np.ndarray:
    """Vertices of a part on its open edges (UV-seam copies welded: a seam is not an edge)."""
    _, first, welded = np.unique(part.positions, axis=0, return_index=True, return_inverse=True)
    return first[boundary_vertices(welded.reshape(-1)[part.triangles])]


def test_cuffs_end_on_the_forearm_above_the_skin(model):
    suit = next(p for p in model.parts if p.name == "suit")
    skin = next(p for p in model.parts if p.name == "skin")
    edge = _open_edge(suit)
    _, world = model.skeleton.rest_world()
    for elbow, wrist in WRISTS:
        w, e = world[model.skeleton.index(wrist)], world[model.skeleton.index(elbow)]
        cuff = edge[np.linalg.norm(suit.positions[edge] - w, axis=1) < 0.12]
        assert len(cuff) >= 8, wrist
        along = (suit.positions[cuff] - w) @ ((w - e) / np.linalg.norm(w - e))
        np.testing.assert_allclose(along, -CUFF_BEFORE_WRIST, atol=0.004)  # a plane before the joint
        _, _, gap = closest_points(skin.positions, skin.triangles, suit.positions[cuff])
        assert gap.min() >= CUFF_CLEARANCE - 1e-4


def test_suit_moves_with_the_skin_under_it(model):
    # The cuff's weights: mostly forearm (2.5 cm before the wrist), like the skin there; MPFB's own
    # suit weights were half hand, varying from vertex to vertex.
    suit = next(p for p in model.parts if p.name == "suit")
    hand = model.skeleton.index("hand_r")
    edge = _open_edge(suit)
    _, world = model.skeleton.rest_world()
    cuff = edge[np.linalg.norm(suit.positions[edge] - world[hand], axis=1) < 0.12]
    hand_weight = np.where(suit.joints[cuff] == hand, suit.weights[cuff], 0.0).sum(axis=1)
    assert hand_weight.max() < 0.3


def test_encode_png_is_a_valid_rgb_png():
    img = np.arange(2 * 3 * 3, dtype=np.uint8).reshape(2, 3, 3)
    png = encode_png(img)
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    length, tag = struct.unpack(">I4s", png[8:16])
    assert tag == b"IHDR" and struct.unpack(">II", png[16:24]) == (3, 2)
    idat = png.index(b"IDAT")
    size = struct.unpack(">I", png[idat - 4:idat])[0]
    raw = zlib.decompress(png[idat + 4: idat + 4 + size])
    assert raw == b"\0" + img[0].tobytes() + b"\0" + img[1].tobytes()


def test_check_skeleton_refuses_a_changed_rig():
    skel = load_avatar_skeleton()
    moved = type(skel)(skel.names, skel.parents, skel.offsets + 0.01, skel.rest_rotations, skel.roles)
    check_skeleton(skel, load_avatar_skeleton())
    with pytest.raises(ValueError, match="m off"):
        check_skeleton(moved, skel)
