"""The real server (werkzeug on a free port, in a thread): pages and assets, concurrent realisations,
and an MP4 of an upstream example rendered by the real render page (web/dist), followed over SSE."""

from __future__ import annotations

import json
import threading
import urllib.error
import urllib.request
from concurrent.futures import ThreadPoolExecutor

import pytest
from pages.video_media import ffprobe, frame_hashes
from test_web_support import build_web

from converter.realize import LEAD_OUT
from server import close_app, create_app

pytestmark = pytest.mark.e2e


@pytest.fixture(scope="module")
def base_url(tmp_path_factory):
    from werkzeug.serving import make_server

    build_web()
    app = create_app({"work_dir": str(tmp_path_factory.mktemp("video")), "job_rate": 0})
    httpd = make_server("127.0.0.1", 0, app, threaded=True)
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{httpd.server_port}"
    httpd.shutdown()
    close_app(app)


def fetch(url: str, data: bytes | None = None, method: str | None = None, headers: dict | None = None):
    req = urllib.request.Request(url, data=data, method=method, headers=headers or {})
    try:
        with urllib.request.urlopen(req, timeout=120) as resp:
            return resp.status, dict(resp.headers), resp.read()
    except urllib.error.HTTPError as err:
        return err.code, dict(err.headers), err.read()


def test_pages_and_assets_with_cors(base_url):
    for path, marker in [("/", b"<html"), ("/render.html", b"<canvas"), ("/mms-player.js", b""),
                         ("/assets/avatar.glb", b"glTF")]:
        status, headers, body = fetch(base_url + path, headers={"Origin": "https://elsewhere.example"})
        assert status == 200, path
        assert marker.lower() in body[:4000].lower(), path
        assert headers.get("Access-Control-Allow-Origin") == "*", path


def test_eight_parallel_realisations_all_succeed(base_url, shared_dir):
    data = (shared_dir / "mms-examples" / "TorsoRot-INDEX-X7.mms.csv").read_bytes()
    url = f"{base_url}/api/realize?format=glb"
    with ThreadPoolExecutor(8) as pool:
        answers = list(pool.map(lambda _: fetch(url, data, "POST", {"Content-Type": "text/csv"}), range(8)))
    assert [a[0] for a in answers] == [200] * 8
    assert len({a[2] for a in answers}) == 1 and answers[0][2][:4] == b"glTF"


def test_bad_request_over_http(base_url):
    status, headers, body = fetch(f"{base_url}/api/realize", b"maingloss,duration\nINDEX,-3\n", "POST")
    assert status == 400 and headers["Content-Type"].startswith("application/json")
    error = json.loads(body)["errors"][0]
    assert (error["row"], error["column"]) == (1, "duration")


def test_mp4_of_an_upstream_example_on_the_real_page(base_url, shared_dir, tmp_path):
    data = (shared_dir / "mms-examples" / "HandRot-INDEX-X5.mms.csv").read_bytes()
    _, _, plan = fetch(f"{base_url}/api/check", data, "POST")
    duration = json.loads(plan)["duration"]
    query = "res-x=320&res-y=568&render-size-pct=50&fps=10&subtitles=1"
    status, headers, body = fetch(f"{base_url}/api/video?{query}", data, "POST", {"Content-Type": "text/csv"})
    assert status == 202, body
    job = json.loads(body)
    events = []
    with urllib.request.urlopen(f"{base_url}/api/video/{job['id']}/events", timeout=300) as stream:
        kind = None
        for raw in stream:
            line = raw.decode().rstrip("\n")
            if line.startswith("event: "):
                kind = line[7:]
            elif line.startswith("data: "):
                events.append((kind, json.loads(line[6:])))
                if kind in ("done", "failed", "cancelled"):
                    break
    assert events[-1][0] == "done", events[-1]
    status, headers, mp4 = fetch(f"{base_url}/api/video/{job['id']}/file")
    assert status == 200 and headers["Content-Type"] == "video/mp4"
    path = tmp_path / "example.mp4"
    path.write_bytes(mp4)
    info = ffprobe(path)
    assert info["codec"] == "h264" and (info["width"], info["height"]) == (160, 284)
    assert info["fps"] == pytest.approx(10.0)
    assert abs(info["duration"] - (duration + LEAD_OUT)) <= 1 / 10 + 1e-6  # the rows, then back to rest
    hashes = frame_hashes(path, 160, 284)
    assert len(set(hashes)) > len(hashes) // 3, "the avatar does not move"
    status, _, vtt = fetch(f"{base_url}/api/video/{job['id']}/vtt")
    assert status == 200 and vtt.decode().startswith("WEBVTT") and vtt.decode().count("INDEX") == 5


def _render_over_http(base_url: str, data: bytes, query: str, tmp_path, name: str):
    import time

    status, _, body = fetch(f"{base_url}/api/video?{query}", data, "POST", {"Content-Type": "text/csv"})
    assert status == 202, body
    job_id = json.loads(body)["id"]
    end = time.time() + 300
    while time.time() < end:
        job = json.loads(fetch(f"{base_url}/api/video/{job_id}")[2])
        if job["state"] in ("done", "failed", "cancelled"):
            break
        time.sleep(0.2)
    assert job["state"] == "done", job
    path = tmp_path / name
    path.write_bytes(fetch(f"{base_url}/api/video/{job_id}/file")[2])
    return path


def test_real_page_renders_are_reproducible(base_url, shared_dir, tmp_path):
    data = (shared_dir / "mms-examples" / "HandRot-INDEX-X5.mms.csv").read_bytes()
    query = "res-x=160&res-y=284&fps=10&camera=three-quarter"
    first, second = (frame_hashes(_render_over_http(base_url, data, query, tmp_path, f"{k}.mp4"), 160, 284)
                     for k in (1, 2))
    assert first == second and len(first) == 35 + round(LEAD_OUT * 10)  # 3.4 s of rows, the return to rest


@pytest.mark.parametrize("route", ["webcodecs", "ffmpeg"])
def test_real_page_encodes_the_same_picture_with_and_without_the_subtitle_compose(base_url, shared_dir,
                                                                                  tmp_path, route):
    """Without subtitles the encoder reads the WebGL canvas itself (no copy into the 2D canvas): the
    picture is the one the composed path gives, above the subtitle band, and it moves."""
    import numpy as np
    from pages.video_media import decoded_frames

    data = (shared_dir / "mms-examples" / "HandRot-INDEX-X5.mms.csv").read_bytes()
    frames = {}
    for subs in ("0", "1"):
        path = _render_over_http(base_url, data, f"res-x=160&res-y=284&fps=10&route={route}&subtitles={subs}",
                                 tmp_path, f"{route}-subs{subs}.mp4")
        frames[subs] = np.frombuffer(decoded_frames(path), np.uint8).reshape(-1, 284, 160, 3).astype(float)
    plain, titled = frames["0"], frames["1"]
    assert plain.shape == titled.shape
    assert np.abs(plain[:, :220] - titled[:, :220]).mean() < 2.0
    assert np.abs(np.diff(plain, axis=0)).mean() > 0.05, "the frames do not change"
    assert plain.mean() > 20, "the picture is black"
