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


def _prims(doc):
    return [(m["name"], p) for m in doc.json["meshes"] for p in m["primitives"]]


def test_same_model_within_the_quantisation_steps(pair):
    src, web = pair
    for key in ("nodes", "skins", "materials", "scenes"):
        strip = [{k: v for k, v in x.items() if k != "inverseBindMatrices"} for x in src.json[key]]
        assert strip == [{k: v for k, v in x.items() if k != "inverseBindMatrices"} for x in web.json[key]]
    assert [m.get("extras") for m in src.json["meshes"]] == [m.get("extras") for m in web.json["meshes"]]
    ibm = [doc.json["skins"][0]["inverseBindMatrices"] for doc in (src, web)]
    np.testing.assert_array_equal(accessor_values(src, ibm[0]), accessor_values(web, ibm[1]))
    for (name, a), (_, b) in zip(_prims(src), _prims(web), strict=True):
        def both(key, pa=a, pb=b):
            return accessor_values(src, pa["attributes"][key]), accessor_values(web, pb["attributes"][key])

        p0, p1 = both("POSITION")
        assert np.abs(p0 - p1).max() <= POSITION_GRID / 2 + 1e-9, name
        n0, n1 = both("NORMAL")
        assert np.abs(n0 - n1).max() <= 0.5 / 127 + 1e-6, name
        u0, u1 = both("TEXCOORD_0")
        assert np.abs(u0 - u1).max() <= 0.5 / 65535 + 1e-6, name
        w0, w1 = both("WEIGHTS_0")
        np.testing.assert_allclose(w1.sum(axis=1), 1.0, atol=1e-12)  # exactly 65535 / 65535
        assert np.abs(w0 - w1).max() <= 1 / 65535 + 1e-6, name
        j0, j1 = both("JOINTS_0")
        np.testing.assert_array_equal(j0, j1)
        np.testing.assert_array_equal(accessor_values(src, a["indices"]), accessor_values(web, b["indices"]))
        for t0, t1 in zip(a.get("targets", []), b.get("targets", []), strict=True):
            d0, d1 = accessor_values(src, t0["POSITION"]), accessor_values(web, t1["POSITION"])
            assert np.abs(d0 - d1).max() <= 0.5 / 32767 + 1e-7, name
            m0, m1 = accessor_values(src, t0["NORMAL"]), accessor_values(web, t1["NORMAL"])
            assert np.abs(m0 - m1).max() <= 0.5 / 127 + 1e-6, name


def test_exact_weights_keep_sums_and_order():
    w = np.array([[0.5, 0.3, 0.2, 0.0], [1 / 3, 1 / 3, 1 / 3, 0.0], [0.999999, 1e-6, 0.0, 0.0]])
    q = exact_weights(w, 255)
    assert q.sum(axis=1).tolist() == [255, 255, 255]
    assert np.abs(q / 255 - w).max() <= 1 / 255
    assert q[2].tolist() == [255, 0, 0, 0]
