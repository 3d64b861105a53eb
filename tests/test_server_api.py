"""The HTTP API through Flask's test client: answers, formats, limits, and hostile input (always a 4xx)."""

from __future__ import annotations

import io
import json
import logging

import pytest

from converter.realize import LEAD_OUT
from server import close_app, create_app
from server.config import ServerConfig

SMALL_MMS = b"maingloss,duration,transition\nINDEX,0.4,0.2\nNICHT,0.5,0.2\n"


@pytest.fixture(scope="module")
def app(tmp_path_factory):
    app = create_app({"work_dir": str(tmp_path_factory.mktemp("video")), "max_rows": 50,
                      "max_request_bytes": 200_000, "max_duration": 120.0})
    yield app
    close_app(app)


@pytest.fixture()
def client(app):
    return app.test_client()


@pytest.fixture()
def no_500(caplog):
    """Proves a request never reached the unexpected-error handler (which logs at ERROR)."""
    caplog.set_level(logging.ERROR, logger="server.errors")
    yield
    assert not [r for r in caplog.records if r.name == "server.errors"], "a request hit the 500 handler"


def _errors(resp) -> list[dict]:
    body = resp.get_json()
    assert isinstance(body, dict) and body["errors"], body
    for e in body["errors"]:
        assert {"row", "column", "message"} <= set(e)
    return body["errors"]


def example(shared_dir, name: str) -> bytes:
    return (shared_dir / "mms-examples" / name).read_bytes()


# -- check ------------------------------------------------------------------------------------------
def test_check_upstream_example_answers_the_plan(client, shared_dir, no_500):
    data = example(shared_dir, "Duration-INDEX-X6.mms.csv")
    resp = client.post("/api/check", data=data, content_type="text/csv")
    assert resp.status_code == 200
    body = resp.get_json()
    assert len(body["rows"]) == 6 and body["errors"] == []
    assert body["duration"] == pytest.approx(max(r["end"] for r in body["rows"]))
    assert [r["gloss"] for r in body["rows"]] == ["INDEX"] * 6


def test_check_matches_the_cli_json(app, client, shared_dir):
    from converter.pipeline import check
    from converter.timeline.planner import PlanOptions

    data = example(shared_dir, "HandReloc-INDEX-X9.mms.csv")
    expected = check(data, app.extensions["mms_player"].engine.dictionary, PlanOptions()).to_dict()
    assert client.post("/api/check", data=data).get_json() == json.loads(json.dumps(expected))


def test_check_multipart_upload(client, shared_dir):
    data = example(shared_dir, "Hold-INDEX-X6.mms.csv")
    resp = client.post("/api/check", data={"file": (io.BytesIO(data), "Hold.mms.csv")},
                       content_type="multipart/form-data")
    assert resp.status_code == 200 and len(resp.get_json()["rows"]) == 8


def test_check_errors_name_row_and_column(client, no_500):
    resp = client.post("/api/check", data=b"maingloss,duration\nINDEX,abc\nNOSUCHSIGN,0.5\n")
    assert resp.status_code == 400
    errors = _errors(resp)
    assert {(e["row"], e["column"]) for e in errors} >= {(1, "duration"), (2, "maingloss")}


# -- realize ----------------------------------------------------------------------------------------
@pytest.mark.parametrize("fmt, magic", [("glb", b"glTF"), ("gltf", b"{"), ("bvh", b"HIERARCHY"),
                                        ("json", b"{")])
def test_realize_formats(client, fmt, magic, no_500):
    resp = client.post(f"/api/realize?format={fmt}&fps=30", data=SMALL_MMS)
    assert resp.status_code == 200, resp.data[:300]
    assert resp.data.startswith(magic)
    assert "attachment" in resp.headers["Content-Disposition"]


def test_realize_glb_carries_rows_and_duration(client):
    from converter.gltf import read_glb

    doc = read_glb(client.post("/api/realize?format=glb", data=SMALL_MMS).data).json
    extras = doc["animations"][0]["extras"]
    assert [r["gloss"] for r in extras["rows"]] == ["INDEX", "NICHT"]
    assert extras["duration"] == pytest.approx(1.3 + LEAD_OUT, abs=0.02)  # the rows, then back to rest


def test_realize_embed_avatar_makes_a_bigger_file(client):
    plain = client.post("/api/realize?format=glb", data=SMALL_MMS).data
    embedded = client.post("/api/realize?format=glb&embed_avatar=1", data=SMALL_MMS).data
    assert len(embedded) > len(plain) + 10_000


def test_realize_paths_for_the_overlay(client, shared_dir):
    resp = client.post("/api/realize?format=paths", data=example(shared_dir, "HandReloc-INDEX-X9.mms.csv"))
    body = resp.get_json()
    assert resp.status_code == 200 and len(body["rows"]) == 9
    moved = [p for p in body["hand_paths"] if p["before"] != p["after"]]
    assert moved and all(len(p["times"]) == len(p["after"]) for p in body["hand_paths"])


def test_realize_options_change_the_answer(client):
    base = client.post("/api/realize?format=json&fps=30", data=SMALL_MMS).get_json()
    mirrored = client.post("/api/realize?format=json&fps=30&mirror=true", data=SMALL_MMS).get_json()
    faster = client.post("/api/realize?format=json&fps=10", data=SMALL_MMS).get_json()
    assert base["animData"] != mirrored["animData"]
    assert len(faster["animData"]) < len(base["animData"])


def test_upstream_animation_route(client, shared_dir):
    data = example(shared_dir, "HeadRot-INDEX-X8.mms.csv")
    resp = client.post("/api/mms/animation", data={"file": (io.BytesIO(data), "HeadRot.mms.csv")},
                       content_type="multipart/form-data")
    assert resp.status_code == 200
    body = resp.get_json()
    assert set(body) == {"bones", "samplingRate", "animData"}
    assert float(body["samplingRate"]) == pytest.approx(1 / 60)
    frame = body["animData"][0]["rotationsDatas"]
    assert len(frame) == len(body["bones"]) and len(frame[0]["boneRotation"]) == 4


# -- dictionary -------------------------------------------------------------------------------------
def test_dictionary_lists_glosses_with_classes_and_durations(client):
    body = client.get("/api/dictionary").get_json()
    glosses = {g["gloss"]: g for g in body["glosses"]}
    assert body["count"] == len(glosses) and "INDEX" in glosses
    assert glosses["INDEX"]["class"] == "signs" and glosses["INDEX"]["duration"] > 0
    assert any(g["class"] == "fa" for g in body["glosses"])


def test_one_sign_preview(client):
    glb = client.get("/api/dictionary/INDEX?format=glb")
    assert glb.status_code == 200 and glb.data[:4] == b"glTF"
    paths = client.get("/api/dictionary/fa:A?format=paths").get_json()
    assert paths["rows"][0]["gloss"] == "fa:A"


@pytest.mark.parametrize("gloss", ["../../etc/passwd", "..%2F..%2Fetc%2Fpasswd", "%2Fetc%2Fpasswd",
                                   "C:%5CWindows%5Cwin.ini", "INDEX%00.glb", "x" * 5000])
def test_path_like_gloss_names_are_404(client, gloss, no_500):
    resp = client.get(f"/api/dictionary/{gloss}?format=glb")
    assert resp.status_code == 404
    assert b"root:" not in resp.data and _errors(resp)[0]["code"] in ("unknown-gloss", "http-404")


# -- hostile and bad requests -----------------------------------------------------------------------
HOSTILE = {
    "empty": (b"", "text/csv"),
    "binary": (bytes(range(256)) * 10, "application/octet-stream"),
    "path as body": (b"/etc/passwd", "text/plain"),
    "garbage multipart": (b"--b\r\nContent-Disposition: form-data\r\n\r\n\x00\xff--",
                          "multipart/form-data; boundary=b"),
    "multipart no boundary": (b"abc", "multipart/form-data"),
    "json": (b'{"maingloss": "INDEX"}', "application/json"),
    "path-like gloss": (b"maingloss\n../../etc/passwd\n", "text/csv"),
    "header only": (b"maingloss,duration\n", "text/csv"),
    "huge numbers": (b"maingloss,duration,transition\nINDEX,1e308,1e308\n", "text/csv"),
    "negative": (b"maingloss,duration,transition\nINDEX,-1,-5\n", "text/csv"),
    "hold first": (b"maingloss\n<HOLD>\n", "text/csv"),
    "many parts": (b"".join(b"--b\r\nContent-Disposition: form-data; name=\"f%d\"\r\n\r\nx\r\n" % k
                            for k in range(50)) + b"--b--\r\n", "multipart/form-data; boundary=b"),
}


ROUTES = ["/api/check", "/api/realize?format=glb", "/api/mms/animation", "/api/video"]


@pytest.mark.parametrize("route", ROUTES)
@pytest.mark.parametrize("name", sorted(HOSTILE))
def test_hostile_bodies_get_a_4xx(client, route, name, no_500):
    data, ctype = HOSTILE[name]
    resp = client.post(route, data=data, content_type=ctype)
    assert 400 <= resp.status_code < 500, (resp.status_code, resp.data[:300])
    assert b"root:" not in resp.data
    _errors(resp)


def test_too_large_request_is_413(client, no_500):
    resp = client.post("/api/check", data=b"maingloss\n" + b"INDEX\n" * 60_000)
    assert resp.status_code == 413 and _errors(resp)


def test_a_million_rows_is_refused_before_parsing(tmp_path, no_500):
    app = create_app({"work_dir": str(tmp_path), "max_request_bytes": 20_000_000, "max_rows": 1000})
    try:
        resp = app.test_client().post("/api/realize", data=b"maingloss\n" + b"INDEX\n" * 1_000_000)
        assert resp.status_code == 413 and _errors(resp)[0]["code"] == "too-many-rows"
    finally:
        close_app(app)


def test_row_limit_counts_rows_not_lines(client):
    resp = client.post("/api/check", data=b"maingloss,duration\n" + b"INDEX,0.2\n" * 51)
    assert resp.status_code == 413 and _errors(resp)[0]["code"] == "too-many-rows"


def test_duration_limit(client, no_500):
    resp = client.post("/api/realize", data=b"maingloss,duration\n" + b"INDEX,5\n" * 30)
    assert resp.status_code == 413 and _errors(resp)[0]["code"] == "too-long"


@pytest.mark.parametrize("query, field", [("format=zip", "format"), ("fps=0", "fps"), ("fps=abc", "fps"),
                                          ("fps=nan", "fps"), ("mode=sideways", "mode"),
                                          ("mirror=perhaps", "mirror"), ("fps=1e9", "fps")])
def test_bad_parameters_name_the_field(client, query, field, no_500):
    resp = client.post(f"/api/realize?{query}", data=SMALL_MMS)
    assert resp.status_code == 400
    assert field in {e.get("field") for e in _errors(resp)}


@pytest.mark.parametrize("query, field", [("res-x=0", "res-x"), ("res-y=99999", "res-y"),
                                          ("render-size-pct=500", "render-size-pct"), ("fps=2.5", "fps"),
                                          ("camera=../../x", "camera"), ("route=gpu", "route"),
                                          ("mirror=perhaps", "mirror"), ("mode=sideways", "mode")])
def test_bad_video_parameters(client, query, field, no_500):
    resp = client.post(f"/api/video?{query}", data=SMALL_MMS)
    assert resp.status_code == 400 and field in {e.get("field") for e in _errors(resp)}


def test_unknown_routes_and_methods_are_json(client, no_500):
    assert _errors(client.get("/api/nothing-here"))[0]["code"] == "http-404"
    resp = client.get("/api/realize")
    assert resp.status_code == 405 and _errors(resp)
    assert client.get("/api/video/not-a-job").status_code == 404
    assert client.get("/api/video/" + "0" * 32 + "/file").status_code == 404


def test_unexpected_exceptions_become_a_500_without_trace(tmp_path, caplog):
    app = create_app({"work_dir": str(tmp_path)})
    app.add_url_rule("/api/boom", "boom", lambda: 1 / 0)
    caplog.set_level(logging.CRITICAL, logger="server.errors")
    try:
        resp = app.test_client().get("/api/boom")
    finally:
        close_app(app)
    assert resp.status_code == 500
    assert _errors(resp)[0]["message"] == "internal server error"
    assert b"Traceback" not in resp.data and b"ZeroDivision" not in resp.data


# -- CORS, pages, OpenAPI ---------------------------------------------------------------------------
def test_cors_preflight_and_headers(client):
    pre = client.options("/api/realize", headers={"Origin": "https://example.org",
                                                   "Access-Control-Request-Method": "POST",
                                                   "Access-Control-Request-Headers": "Content-Type"})
    assert pre.status_code == 200
    assert pre.headers["Access-Control-Allow-Origin"] == "*"
    assert "POST" in pre.headers["Access-Control-Allow-Methods"]
    assert "Content-Type" in pre.headers["Access-Control-Allow-Headers"]
    avatar = client.get("/assets/avatar.glb", headers={"Origin": "https://example.org"})
    assert avatar.status_code == 200 and avatar.data[:4] == b"glTF"
    assert avatar.headers["Access-Control-Allow-Origin"] == "*"


def test_cors_can_be_restricted(tmp_path):
    app = create_app({"work_dir": str(tmp_path), "cors_origins": "https://a.example"})
    try:
        c = app.test_client()
        ok = c.get("/api/dictionary", headers={"Origin": "https://a.example"})
        other = c.get("/api/dictionary", headers={"Origin": "https://b.example"})
    finally:
        close_app(app)
    assert ok.headers["Access-Control-Allow-Origin"] == "https://a.example"
    assert "Access-Control-Allow-Origin" not in other.headers


def test_static_files_stay_inside_the_web_build(client, no_500):
    for url in ("/../pyproject.toml", "/assets/../../pyproject.toml", "/%2e%2e/pyproject.toml",
                "/export/../../pyproject.toml", "/export/mms-export.js.map"):
        resp = client.get(url)
        assert resp.status_code == 404 and b"[project]" not in resp.data


def test_export_module_is_served(client):
    assert b"exportMp4" in client.get("/export/mms-export.js").data
    assert client.get("/export/mediabunny.mjs").status_code == 200


def test_openapi_documents_every_api_route(app, client):
    spec = client.get("/api/openapi.json").get_json()
    assert spec["openapi"].startswith("3.")
    documented = {p.replace("{", "<").replace("}", ">") for p in spec["paths"]}
    for rule in app.url_map.iter_rules():
        if rule.rule.startswith("/api/"):
            path = rule.rule.replace("<path:", "<").replace("<int:", "<")
            assert path in documented, f"{rule.rule} is not in server/openapi.json"


def test_config_from_environment_and_unknown_keys():
    cfg = ServerConfig.from_sources({"max_rows": 7}, environ={"MMS_PLAYER_MAX_FPS": "30",
                                                              "MMS_PLAYER_VIDEO_WORKERS": "3"})
    assert (cfg.max_rows, cfg.max_fps, cfg.video_workers) == (7, 30.0, 3)
    with pytest.raises(ValueError, match="unknown server config"):
        ServerConfig.from_sources({"max_rowz": 7}, environ={})


def test_raw_csv_labelled_as_urlencoded_is_the_mms(client):
    """curl -d and urllib label a raw body as a form; it is still the MMS."""
    resp = client.post("/api/check", data=SMALL_MMS, content_type="application/x-www-form-urlencoded")
    assert resp.status_code == 200 and len(resp.get_json()["rows"]) == 2
    form = client.post("/api/check?mode=relative", data={"file": SMALL_MMS.decode()})
    assert form.status_code == 200 and len(form.get_json()["rows"]) == 2


def test_video_without_the_web_build_is_503(tmp_path, no_500):
    app = create_app({"work_dir": str(tmp_path), "render_page": str(tmp_path / "missing.html")})
    try:
        resp = app.test_client().post("/api/video", data=SMALL_MMS)
    finally:
        close_app(app)
    assert resp.status_code == 503 and _errors(resp)[0]["code"] == "not-built"


@pytest.mark.parametrize("route", ["/api/check", "/api/realize?format=json&fps=10"])
def test_fuzzed_bodies_never_reach_the_500_handler(app, route, caplog):
    from hypothesis import HealthCheck, given, settings
    from hypothesis import strategies as st

    caplog.set_level(logging.ERROR, logger="server.errors")
    client = app.test_client()
    cell = st.one_of(st.sampled_from(["INDEX", "NICHT", "<HOLD>", "fa:A", "../x", "", "0", "-1", "1e9", "nan",
                                      "30%", "0,5", "\x00", "\ufeff", '"', ";"]), st.text(max_size=8))
    header = st.lists(st.sampled_from(["maingloss", "duration", "transition", "framestart", "frameend",
                                       "domarm", "headrotx", "headroty", "headrotz", "junk"]), min_size=1,
                      max_size=5)

    @settings(max_examples=40, deadline=None, suppress_health_check=list(HealthCheck))
    @given(header, st.lists(st.lists(cell, min_size=1, max_size=5), max_size=6), st.binary(max_size=64))
    def check(cols, rows, noise):
        body = (",".join(cols) + "\n" + "\n".join(",".join(r) for r in rows)).encode("utf-8", "replace")
        for data in (body, noise, body + noise):
            resp = client.post(route, data=data, content_type="text/csv")
            assert resp.status_code in (200, 400, 404, 413), (resp.status_code, data)

    check()
    assert not [r for r in caplog.records if r.name == "server.errors"]


def test_bvh_from_a_bvh_dictionary_stays_on_its_rig(shared_dir, tmp_path, no_500):
    """With upstream's BVH dictionary, /api/realize?format=bvh writes on upstream's rig (as the CLI)."""
    app = create_app({"work_dir": str(tmp_path),
                      "dictionary": str(shared_dir / "reference" / "upstream" / "dictionary")})
    try:
        resp = app.test_client().post("/api/realize?format=bvh", data=SMALL_MMS, content_type="text/csv")
    finally:
        close_app(app)
    assert resp.status_code == 200
    text = resp.get_data(as_text=True)
    assert text.startswith("HIERARCHY") and "ROOT Bone_Root" in text and "Bone_R_Hand" in text
