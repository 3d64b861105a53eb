"""Compressed answers (server/compression.py): brotli or gzip as asked, Vary and Content-Encoding set,
the same bytes once decoded; partial content, small answers and media as they are."""

from __future__ import annotations

import gzip

import brotli
import pytest
import zstandard

from converter.avatar import web_avatar_path
from server import close_app, create_app
from server.compression import INTERACTIVE_LEVELS, LIVE_LEVELS, choose


@pytest.fixture(scope="module")
def app(tmp_path_factory):
    dist = tmp_path_factory.mktemp("dist")
    (dist / "mms-player.js").write_text("export const x = 1;\n" * 500, encoding="utf-8")
    (dist / "tiny.js").write_text("export {};\n", encoding="utf-8")
    app = create_app({"work_dir": str(tmp_path_factory.mktemp("video")), "web_dist": str(dist)})
    yield app
    close_app(app)


@pytest.fixture()
def client(app):
    return app.test_client()


def decode(resp) -> bytes:
    coding = resp.headers.get("Content-Encoding")
    return {"br": brotli.decompress, "gzip": gzip.decompress, "zstd": zstandard.decompress,
            None: lambda b: b}[coding](resp.data)


@pytest.mark.parametrize("accept, coding", [("gzip, deflate, br, zstd", "br"), ("gzip", "gzip"),
                                            ("br;q=0.5, gzip", "gzip"), ("identity", None), ("", None)])
def test_widget_bundle_coded_as_asked(client, app, accept, coding):
    resp = client.get("/mms-player.js", headers={"Accept-Encoding": accept})
    assert resp.status_code == 200
    assert resp.headers.get("Content-Encoding") == coding
    assert "Accept-Encoding" in resp.headers.get("Vary", "")
    assert decode(resp) == ("export const x = 1;\n" * 500).encode()
    if coding:
        assert int(resp.headers["Content-Length"]) == len(resp.data) < 10_000 / 4


def test_avatar_and_animation_go_compressed(client):
    resp = client.get("/assets/avatar.glb", headers={"Accept-Encoding": "br"})
    assert resp.headers["Content-Encoding"] == "br" and resp.mimetype == "model/gltf-binary"
    raw = web_avatar_path().read_bytes()
    assert decode(resp) == raw and len(resp.data) < 0.6 * len(raw)
    again = client.get("/assets/avatar.glb", headers={"Accept-Encoding": "br"})
    assert again.data == resp.data  # from the cache: the same coding of the same file
    glb = client.post("/api/realize?format=glb", data="maingloss,duration\nINDEX,0.5\nNICHT,0.5\n",
                      headers={"Content-Type": "text/csv", "Accept-Encoding": "gzip"})
    assert glb.status_code == 200 and glb.headers["Content-Encoding"] == "gzip"
    assert decode(glb)[:4] == b"glTF"


def test_partial_small_and_conditional_answers_as_they_are(client):
    part = client.get("/mms-player.js", headers={"Accept-Encoding": "br", "Range": "bytes=0-99"})
    assert part.status_code == 206 and "Content-Encoding" not in part.headers and len(part.data) == 100
    tiny = client.get("/tiny.js", headers={"Accept-Encoding": "br"})
    assert tiny.status_code == 200 and "Content-Encoding" not in tiny.headers
    first = client.get("/assets/avatar.glb", headers={"Accept-Encoding": "br"})
    etag = first.headers["ETag"]
    assert etag.startswith('W/"')  # weak: the same content in another coding
    cached = client.get("/assets/avatar.glb", headers={"Accept-Encoding": "br", "If-None-Match": etag})
    assert cached.status_code == 304


def test_choose_follows_q_values():
    assert choose("gzip;q=1, br;q=0.9") == "gzip"
    assert choose("br;q=0, gzip") == "gzip"
    assert choose("br;q=0") is None
    assert choose("deflate") is None
    assert choose("*") is None
    assert choose("zstd") is None  # files and live answers: brotli or gzip only
    assert choose("gzip, deflate, br, zstd") == "br"
    assert choose("gzip, deflate, br, zstd", INTERACTIVE_LEVELS) == "zstd"  # on a tie
    assert choose("zstd;q=0.5, br", INTERACTIVE_LEVELS) == "br"


def test_the_editors_answers_are_coded_fast(client):
    # /api/edit is waited on with a hand on a slider: coded at the interactive level (brotli 2), other
    # live answers at the usual one (brotli 4).
    mms = "maingloss,duration\nINDEX,0.5\nNICHT,0.5\n"
    headers = {"Content-Type": "text/csv", "Accept-Encoding": "br"}
    edit = client.post("/api/edit", data=mms, headers=headers)
    assert edit.status_code == 200 and edit.headers["Content-Encoding"] == "br"
    raw = brotli.decompress(edit.data)
    assert raw[:4] == b"glTF" and edit.data == brotli.compress(raw, quality=INTERACTIVE_LEVELS["br"])
    glb = client.post("/api/realize?format=glb", data=mms, headers=headers)
    raw = brotli.decompress(glb.data)
    usual, fast = (brotli.compress(raw, quality=q) for q in (LIVE_LEVELS["br"], INTERACTIVE_LEVELS["br"]))
    assert glb.data == usual != fast


def test_the_editors_answers_go_in_zstd_where_taken(client):
    # what Chromium asks (it decodes zstd): the interactive answer in zstd, the same GLB once decoded;
    # the avatar file in brotli all the same
    mms = "maingloss,duration\nINDEX,0.5\nNICHT,0.5\n"
    accept = "gzip, deflate, br, zstd"

    def post(coding):
        headers = {"Content-Type": "text/csv", "Accept-Encoding": coding}
        return client.post("/api/edit", data=mms, headers=headers)

    edit, plain = post(accept), post("identity")
    assert edit.status_code == 200 and edit.headers["Content-Encoding"] == "zstd"
    assert decode(edit) == plain.data and plain.data[:4] == b"glTF"
    assert len(edit.data) < 0.8 * len(plain.data)
    avatar = client.get("/assets/avatar.glb", headers={"Accept-Encoding": accept})
    assert avatar.headers["Content-Encoding"] == "br"
