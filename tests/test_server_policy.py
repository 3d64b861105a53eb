"""Who may start video jobs (origins, API key, rate), security headers, strict parameters and the
output limit, through Flask's test client."""

from __future__ import annotations

from pathlib import Path

import pytest

from server import close_app, create_app
from server.config import SERVER_PID_ENV, ServerConfig, default_work_root
from server.guard import RateLimiter

MMS = b"maingloss,duration\nINDEX,1.0\n"
BAD_JOB = "/api/video?fps=abc"  # passes the guard, then fails validation: no export starts


@pytest.fixture()
def make(tmp_path):
    apps = []

    def _make(**config):
        app = create_app({"work_dir": str(tmp_path), **config})
        apps.append(app)
        return app.test_client()

    yield _make
    for app in apps:
        close_app(app)


def _code(resp) -> str:
    return resp.get_json()["errors"][0]["code"]


def test_job_routes_accept_only_their_own_origin_by_default(make):
    c = make()
    evil = c.post(BAD_JOB, data=MMS, content_type="text/plain", headers={"Origin": "https://evil.example"})
    assert evil.status_code == 403 and _code(evil) == "origin-not-allowed"
    assert "Access-Control-Allow-Origin" not in evil.headers
    gone = c.delete("/api/video/" + "0" * 32, headers={"Origin": "https://evil.example"})
    assert gone.status_code == 403
    own = c.post(BAD_JOB, data=MMS, content_type="text/csv", headers={"Origin": "http://localhost"})
    assert own.status_code == 400 and _code(own) == "bad-parameter"
    script = c.post(BAD_JOB, data=MMS, content_type="text/csv")  # no Origin: not a browser page
    assert script.status_code == 400
    # Reading routes stay open to any site, for the widget.
    read = c.post("/api/check", data=MMS, content_type="text/plain", headers={"Origin": "https://evil.example"})
    assert read.status_code == 200 and read.headers["Access-Control-Allow-Origin"] == "*"
    pre = c.options("/api/video", headers={"Origin": "https://evil.example",
                                           "Access-Control-Request-Method": "POST"})
    assert "Access-Control-Allow-Origin" not in pre.headers


def test_allowed_origins_and_their_preflight(make):
    c = make(allowed_origins="https://a.example, https://b.example")
    ok = c.post(BAD_JOB, data=MMS, content_type="text/csv", headers={"Origin": "https://b.example"})
    assert ok.status_code == 400 and ok.headers["Access-Control-Allow-Origin"] == "https://b.example"
    assert c.post(BAD_JOB, data=MMS, headers={"Origin": "https://c.example"}).status_code == 403
    pre = c.options("/api/video", headers={"Origin": "https://a.example",
                                           "Access-Control-Request-Method": "POST",
                                           "Access-Control-Request-Headers": "Authorization"})
    assert pre.headers["Access-Control-Allow-Origin"] == "https://a.example"
    assert "Authorization" in pre.headers["Access-Control-Allow-Headers"]


def test_api_key(make):
    c = make(api_key="s3cret")
    assert _code(c.post(BAD_JOB, data=MMS)) == "api-key"
    assert c.post(BAD_JOB, data=MMS, headers={"Authorization": "Bearer wrong"}).status_code == 401
    assert c.post(BAD_JOB, data=MMS, headers={"Authorization": "Bearer s3cret"}).status_code == 400
    assert c.post(BAD_JOB, data=MMS, headers={"X-API-Key": "s3cret"}).status_code == 400
    assert c.post("/api/check", data=MMS).status_code == 200  # reading routes need no key


def test_job_rate_per_client(make):
    c = make(job_rate=2, job_rate_window=60.0)
    assert [c.post(BAD_JOB, data=MMS).status_code for _ in range(2)] == [400, 400]
    over = c.post(BAD_JOB, data=MMS)
    assert over.status_code == 429 and _code(over) == "rate-limited" and int(over.headers["Retry-After"]) > 0
    other = c.post(BAD_JOB, data=MMS, environ_base={"REMOTE_ADDR": "10.0.0.9"})
    assert other.status_code == 400  # another client has its own budget
    assert c.get("/api/video/" + "0" * 32).status_code == 404  # reading a job is not counted


def test_rate_limiter_window_and_memory():
    limiter = RateLimiter(2, 0.2, max_keys=10)
    assert [limiter.hit("a") for _ in range(2)] == [0.0, 0.0] and limiter.hit("a") > 0
    for i in range(50):
        limiter.hit(f"k{i}")
    assert len(limiter._seen) <= 10


def test_security_headers(make):
    c = make()
    for path in ("/api/dictionary", "/api/openapi.json", "/mms-player.js", "/api/nope"):
        assert c.get(path).headers["X-Content-Type-Options"] == "nosniff", path
    widget = c.get("/mms-player.js")
    assert "X-Frame-Options" not in widget.headers and "Content-Security-Policy" not in widget.headers
    page = c.get("/")
    if page.status_code == 200:  # the web build exists
        csp = page.headers["Content-Security-Policy"]
        script_src = csp.split("script-src")[1].split(";")[0]
        assert script_src.split() == ["'self'", "'wasm-unsafe-eval'"]  # wasm (meshopt); no JS eval or inline
        assert "frame-ancestors 'self'" in csp and "object-src 'none'" in csp
        assert page.headers["X-Frame-Options"] == "SAMEORIGIN"


@pytest.mark.parametrize("query, field", [
    ("/api/check?fps=-1", "fps"),
    ("/api/check?format=../../etc/passwd", "format"),
    ("/api/realize?fps=1_0", "fps"),
    ("/api/realize?fps=%EF%BC%91%EF%BC%90", "fps"),  # full-width digits
    ("/api/realize?fps=%D9%A1%D9%A0", "fps"),  # Arabic-Indic digits
    ("/api/realize?fps=inf", "fps"),
    ("/api/realize?frames=10", "frames"),
    ("/api/mms/animation?format=json", "format"),
    ("/api/video?res-x=16&res-y=16&render-size-pct=1", "render-size-pct"),
    ("/api/video?res_x=100&res_y=100&render_size_pct=10", "render_size_pct"),
])
def test_parameters_a_route_does_not_take_or_cannot_read(make, query, field):
    resp = make().post(query, data=MMS, content_type="text/csv")
    assert resp.status_code == 400, resp.get_json()
    assert field in [e.get("field") for e in resp.get_json()["errors"]]


def test_good_parameters_still_work(make):
    c = make()
    assert c.post("/api/realize?fps=30&format=bvh&mirror=1", data=MMS).status_code == 200
    assert c.post("/api/realize?fps=+2.5e1", data=MMS).status_code == 200
    assert c.post("/api/check?mode=relative&without_inflection=true", data=MMS).status_code == 200
    form = c.post("/api/realize?format=glb", data={"file": (__import__("io").BytesIO(MMS), "a.csv"),
                                                   "fps": "30"}, content_type="multipart/form-data")
    assert form.status_code == 200


def test_output_limit_is_a_413_naming_it_before_realising(make):
    c = make(max_output_values=10_000)
    resp = c.post("/api/mms/animation?fps=120", data=b"maingloss,duration\n" + b"INDEX,5\n" * 3)
    err = resp.get_json()["errors"][0]
    assert resp.status_code == 413 and err["field"] == "max_output_values" and "10,000" in err["message"]
    assert resp.headers["Connection"] == "close"
    assert c.post("/api/mms/animation?fps=10", data=MMS).status_code == 200
    sign = c.get("/api/dictionary/INDEX?fps=120")
    assert sign.status_code in (200, 413)


def test_worker_processes_share_the_masters_video_folder(monkeypatch):
    monkeypatch.setenv(SERVER_PID_ENV, "4242")
    assert ServerConfig.from_sources({}, environ={}).work_path == default_work_root() / "pid-4242"
    assert ServerConfig.from_sources({"work_dir": "/x"}, environ={}).work_path == Path("/x")
    monkeypatch.delenv(SERVER_PID_ENV)
    assert ServerConfig.from_sources({}, environ={}).work_path.name.startswith("pid-")
