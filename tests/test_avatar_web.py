"""The web form of the avatar (assets/avatar/avatar.web.glb): exactly converter/avatar/web.py of the
committed avatar.glb, valid glTF, the same model within the quantisation steps, and smaller."""

from __future__ import annotations

import gzip

import numpy as np
import pytest
from gltf_validator import validate

from converter.avatar import avatar_path, web_avatar_path
from converter.avatar.web import web_avatar_glb
from converter.gltf import accessor_values, read_glb
from converter.gltf.passes.quantise_mesh import POSITION_GRID, exact_weights


@pytest.fixture(scope="module")
def pair():
    return read_glb(avatar_path().read_bytes()), read_glb(web_avatar_path().read_bytes())


def test_committed_web_avatar_is_the_function_of_the_committed_avatar():
    assert web_avatar_glb(avatar_path().read_bytes()) == web_avatar_path().read_bytes(), \
        "assets/avatar/avatar.web.glb is stale: run `mms-player avatar build`"


def test_valid_and_declares_its_extensions():
    report = validate(web_avatar_path())
    assert report["issues"]["numErrors"] == 0 and report["issues"]["numWarnings"] == 0, \
        report["issues"]["messages"][:10]
    js = read_glb(web_avatar_path().read_bytes()).json
    assert set(js["extensionsRequired"]) == {"KHR_mesh_quantization", "EXT_meshopt_compression"}


def test_smaller_on_the_wire():
    src, web = avatar_path().read_bytes(), web_avatar_path().read_bytes()
    assert len(web) < 0.5 * len(src)
    assert len(gzip.compress(web, 9)) < 0.5 * len(gzip.compress(src, 9))


def _corners(doc, mesh_names: set[str]) -> dict[str, dict[str, np.ndarray]]:
    """Per material: every triangle's corners, (T, 3, width) per attribute and per morph target
    (POSITION/NORMAL deltas, zeros for a primitive without targets), in a canonical triangle order."""
    out: dict[str, dict[str, list]] = {}
    for mesh in doc.json["meshes"]:
        if mesh["name"] not in mesh_names:
            continue
        for p in mesh["primitives"]:
            tris = accessor_values(doc, p["indices"]).astype(int).reshape(-1, 3)
            per = out.setdefault(doc.json["materials"][p["material"]]["name"], {})
            for key, acc in p["attributes"].items():
                per.setdefault(key, []).append(accessor_values(doc, acc)[tris])
            n = len(mesh.get("extras", {}).get("targetNames", [])) or 52
            for k in range(n):
                for key in ("POSITION", "NORMAL"):
                    t = p.get("targets")
                    values = accessor_values(doc, t[k][key])[tris] if t else np.zeros(tris.shape + (3,))
                    per.setdefault(f"{key}@{k}", []).append(values)
    canon = {}
    for name, per in out.items():
        per = {k: np.concatenate(v) for k, v in per.items()}
        # Sorted by corner positions on the quantisation grid (exact in both files) and UVs.
        key = np.concatenate([np.round(per["POSITION"] / POSITION_GRID).reshape(len(per["POSITION"]), -1),
                              np.round(per["TEXCOORD_0"] * 65535).reshape(len(per["POSITION"]), -1)], axis=1)
        order = np.lexsort(key.T[::-1])
        canon[name] = {k: v[order] for k, v in per.items()}
    return canon


def test_same_model_within_the_quantisation_steps(pair):
    src, web = pair
    assert web.json["materials"] == src.json["materials"]
    strip = [{k: v for k, v in d.json["skins"][0].items() if k != "inverseBindMatrices"} for d in (src, web)]
    assert strip[0] == strip[1]
    names = [n["name"] for n in web.json["nodes"]]
    assert names == [n["name"] for n in src.json["nodes"]] + ["Body_still"]
    assert web.json["nodes"][:-1] == src.json["nodes"]
    assert web.json["scenes"][0]["nodes"] == src.json["scenes"][0]["nodes"] + [len(names) - 1]
    assert web.json["nodes"][-1]["skin"] == 0
    assert [m.get("extras") for m in src.json["meshes"]] == [m.get("extras") for m in web.json["meshes"][:2]]
    assert "targets" not in web.json["meshes"][2]["primitives"][0]
    ibm = [doc.json["skins"][0]["inverseBindMatrices"] for doc in (src, web)]
    np.testing.assert_array_equal(accessor_values(src, ibm[0]), accessor_values(web, ibm[1]))
    # The same triangles (as corner values) of each material, split over Body and Body_still.
    a_all, b_all = _corners(src, {"Body", "Suit"}), _corners(web, {"Body", "Body_still", "Suit"})
    assert a_all.keys() == b_all.keys()
    for name, a in a_all.items():
        b = b_all[name]
        assert len(a["POSITION"]) == len(b["POSITION"]), name
        assert np.abs(a["POSITION"] - b["POSITION"]).max() <= POSITION_GRID / 2 + 1e-9, name
        assert np.abs(a["NORMAL"] - b["NORMAL"]).max() <= 0.5 / 127 + 1e-6, name
        assert np.abs(a["TEXCOORD_0"] - b["TEXCOORD_0"]).max() <= 0.5 / 65535 + 1e-6, name
        np.testing.assert_allclose(b["WEIGHTS_0"].sum(axis=2), 1.0, atol=1e-12)  # exactly 65535 / 65535
        assert np.abs(a["WEIGHTS_0"] - b["WEIGHTS_0"]).max() <= 1 / 65535 + 1e-6, name
        np.testing.assert_array_equal(a["JOINTS_0"], b["JOINTS_0"])
        if "COLOR_0" in a:
            np.testing.assert_array_equal(a["COLOR_0"], b["COLOR_0"])
        for k in range(52):
            assert np.abs(a[f"POSITION@{k}"] - b[f"POSITION@{k}"]).max() <= 0.5 / 32767 + 1e-7, name
            assert np.abs(a[f"NORMAL@{k}"] - b[f"NORMAL@{k}"]).max() <= 0.5 / 127 + 1e-6, name


def test_exact_weights_keep_sums_and_order():
    w = np.array([[0.5, 0.3, 0.2, 0.0], [1 / 3, 1 / 3, 1 / 3, 0.0], [0.999999, 1e-6, 0.0, 0.0]])
    q = exact_weights(w, 255)
    assert q.sum(axis=1).tolist() == [255, 255, 255]
    assert np.abs(q / 255 - w).max() <= 1 / 255
    assert q[2].tolist() == [255, 0, 0, 0]
