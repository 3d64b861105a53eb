"""Every web asset the server serves comes from the web build (`web_dist`), never from web/src or
node_modules: a server pointed at another build serves that build's files, and says what is missing."""

from __future__ import annotations

import pytest

from server import close_app, create_app


@pytest.fixture()
def build(tmp_path):
    dist = tmp_path / "dist"
    (dist / "export").mkdir(parents=True)
    (dist / "index.html").write_text("<!doctype html><title>built editor</title>")
    (dist / "mms-player.js").write_text("export const built = 1;")
    (dist / "export" / "install.js").write_text("export const builtInstall = 1;")
    (dist / "export" / "mms-export.js").write_text("export const builtExport = 1;")
    return dist


def _client(tmp_path, dist):
    app = create_app({"web_dist": str(dist), "work_dir": str(tmp_path / "work")})
    return app, app.test_client()


def test_pages_and_export_modules_come_from_the_build(tmp_path, build):
    app, client = _client(tmp_path, build)
    try:
        assert b"built editor" in client.get("/").data
        assert client.get("/mms-player.js").data == b"export const built = 1;"
        r = client.get("/export/install.js")
        assert r.status_code == 200 and r.data == b"export const builtInstall = 1;"
        assert r.mimetype == "text/javascript"
        assert client.get("/export/mms-export.js").data == b"export const builtExport = 1;"
        # The muxer is absent from this build: not-built, even though node_modules has it.
        missing = client.get("/export/mediabunny.mjs")
        assert missing.status_code == 404 and missing.get_json()["errors"][0]["code"] == "not-built"
        assert client.get("/export/other.js").status_code == 404
    finally:
        close_app(app)


def test_without_a_build_every_page_says_not_built(tmp_path):
    app, client = _client(tmp_path, tmp_path / "nothing")
    try:
        for url in ("/", "/mms-player.js", "/export/install.js", "/export/mms-export.js"):
            r = client.get(url)
            assert r.status_code == 404 and r.get_json()["errors"][0]["code"] == "not-built", url
    finally:
        close_app(app)
