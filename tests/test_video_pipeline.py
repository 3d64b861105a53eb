"""MP4 export end to end, on the test render page (tests/pages/video_render.html) which reads the
duration and rows from the job's animation GLB: size, fps, duration, H.264, changing and reproducible
frames."""

from __future__ import annotations

import json
import time
from pathlib import Path

import pytest
from pages.video_media import decoded_frames, ffprobe, frame_hashes, wait_for_job

from converter.realize import LEAD_OUT
from server import close_app, create_app

pytestmark = pytest.mark.e2e
ROOT_PAGES = Path(__file__).parent / "pages"
MMS = b"maingloss,duration,transition\nINDEX,0.8,0.2\nNICHT,0.8,0.2\n"  # 2.0 s
LONG_MMS = b"maingloss,duration,transition\nINDEX,30,0.2\n"
SMALL = {"res-x": "320", "res-y": "568", "render-size-pct": "50", "fps": "10"}  # -> 160x284


@pytest.fixture(scope="module")
def video_app(tmp_path_factory):
    app = create_app({"work_dir": str(tmp_path_factory.mktemp("video")),
                      "render_page": str(ROOT_PAGES / "video_render.html"), "video_queue": 2,
                      "job_rate": 0})  # this module starts more exports than one client may
    yield app
    close_app(app)


@pytest.fixture()
def client(video_app):
    return video_app.test_client()


def render(client, mms: bytes = MMS, **params) -> dict:
    resp = client.post("/api/video", query_string={**SMALL, **params}, data=mms, content_type="text/csv")
    assert resp.status_code == 202, resp.get_json()
    assert resp.headers["Location"] == f"/api/video/{resp.get_json()['id']}"
    return wait_for_job(client, resp.get_json()["id"])


def download(client, status: dict, tmp_path, name: str):
    resp = client.get(f"/api/video/{status['id']}/file")
    assert resp.status_code == 200 and resp.mimetype == "video/mp4"
    path = tmp_path / name
    path.write_bytes(resp.data)
    return path


@pytest.mark.parametrize("route", ["webcodecs", "ffmpeg"])
def test_mp4_has_the_asked_codec_size_fps_and_duration(client, tmp_path, route):
    status = render(client, route=route, subtitles="1")
    assert status["state"] == "done", status
    assert (status["width"], status["height"], status["route"]) == (160, 284, route)
    info = ffprobe(download(client, status, tmp_path, f"{route}.mp4"))
    assert info["codec"] == "h264" and (info["width"], info["height"]) == (160, 284)
    assert info["fps"] == pytest.approx(10.0)
    assert info["duration"] == pytest.approx(2.0 + LEAD_OUT, abs=1 / 10 + 1e-6)  # rows, then back to rest
    assert info["frames"] == status["frames_total"] == 20 + round(LEAD_OUT * 10)
    hashes = frame_hashes(tmp_path / f"{route}.mp4", 160, 284)
    assert len(set(hashes)) > 10, "the frames do not change over time"


def test_two_renders_give_identical_frames(video_app, client, tmp_path):
    runs = [frame_hashes(download(client, render(client), tmp_path, f"run{k}.mp4"), 160, 284) for k in (1, 2)]
    assert runs[0] == runs[1]
    session = video_app.extensions["mms_player"].video.sessions[0]
    page = session.cache["render_page"]
    render(client)
    assert session.cache["render_page"] is page  # the page stays open for the next job


def test_routes_draw_the_same_picture(client, tmp_path):
    """Both encoders see the same frames: decoded, they differ only by compression noise."""
    import numpy as np

    frames = []
    for route in ("webcodecs", "ffmpeg"):
        path = download(client, render(client, route=route), tmp_path, f"{route}.mp4")
        raw = decoded_frames(path)
        frames.append(np.frombuffer(raw, np.uint8).reshape(-1, 284, 160, 3).astype(float))
    assert frames[0].shape == frames[1].shape
    assert np.abs(frames[0] - frames[1]).mean() < 6.0


def test_webvtt_beside_the_video(client):
    status = render(client)
    resp = client.get(f"/api/video/{status['id']}/vtt")
    assert resp.status_code == 200 and resp.mimetype == "text/vtt"
    text = resp.get_data(as_text=True)
    assert text.startswith("WEBVTT")
    assert "00:00:00.200 --> 00:00:01.000\nINDEX" in text and "00:00:01.200 --> 00:00:02.000\nNICHT" in text


def test_progress_as_server_sent_events(client):
    job = client.post("/api/video", query_string=SMALL, data=MMS, content_type="text/csv").get_json()
    resp = client.get(f"/api/video/{job['id']}/events")
    assert resp.mimetype == "text/event-stream"
    events = []
    for block in resp.get_data(as_text=True).split("\n\n"):
        lines = dict(line.split(": ", 1) for line in block.splitlines() if line and not line.startswith(":"))
        if lines:
            events.append((lines["event"], json.loads(lines["data"])))
    assert events[-1][0] == "done" and events[-1][1]["progress"] == 1.0
    done = [e[1]["frames_done"] for e in events]
    assert done == sorted(done)


def test_cancel_a_running_job(client):
    job = client.post("/api/video", query_string=SMALL, data=LONG_MMS, content_type="text/csv").get_json()
    end = time.time() + 60
    while client.get(f"/api/video/{job['id']}").get_json()["frames_done"] == 0 and time.time() < end:
        time.sleep(0.05)
    assert client.delete(f"/api/video/{job['id']}").status_code == 200
    status = wait_for_job(client, job["id"])
    assert status["state"] == "cancelled"
    assert client.get(f"/api/video/{job['id']}/file").status_code == 404


def test_queue_is_bounded(client):
    ids, refused = [], 0
    for _ in range(6):
        resp = client.post("/api/video", query_string=SMALL, data=LONG_MMS, content_type="text/csv")
        if resp.status_code == 429:
            refused += 1
            assert resp.get_json()["errors"][0]["code"] == "queue-full"
        else:
            ids.append(resp.get_json()["id"])
    for job_id in ids:
        client.delete(f"/api/video/{job_id}")
    assert refused >= 2 and len(ids) <= 3
    for job_id in ids:
        assert wait_for_job(client, job_id)["state"] == "cancelled"


def test_file_before_done_is_409(client):
    job = client.post("/api/video", query_string=SMALL, data=LONG_MMS, content_type="text/csv").get_json()
    try:
        resp = client.get(f"/api/video/{job['id']}/file")
        assert resp.status_code == 409 and resp.get_json()["errors"][0]["code"] == "not-ready"
    finally:
        client.delete(f"/api/video/{job['id']}")
        wait_for_job(client, job["id"])


def test_too_many_frames_is_refused(client):
    resp = client.post("/api/video", query_string={**SMALL, "fps": "120"},
                       data=b"maingloss,duration\n" + b"INDEX,4.5\n" * 70, content_type="text/csv")
    assert resp.status_code == 413 and resp.get_json()["errors"][0]["code"] == "too-many-frames"


def test_auto_route_picks_webcodecs_when_the_browser_encodes_h264(client):
    status = render(client, route="auto")
    assert status["state"] == "done" and status["route"] == "webcodecs"


def test_mms_in_utf16_reaches_the_page_as_text(client):
    status = render(client, mms=MMS.decode().encode("utf-16"), route="ffmpeg")
    assert status["state"] == "done", status
    assert status["frames_total"] == 20 + round(LEAD_OUT * 10)


def test_without_the_muxer_auto_falls_back_to_ffmpeg(video_app, client, monkeypatch, tmp_path):
    import server.web
    from server.video.capture import drop_render_page

    monkeypatch.setitem(server.web.EXPORT_FILES, "mediabunny.mjs", tmp_path / "absent.mjs")
    for session in video_app.extensions["mms_player"].video.sessions:  # open pages have the muxer loaded
        drop_render_page(session)
    auto = render(client, route="auto")
    assert auto["state"] == "done" and auto["route"] == "ffmpeg"
    forced = render(client, route="webcodecs")
    assert forced["state"] == "failed" and "mediabunny" in forced["error"]


def test_subtitles_are_burned_in_at_the_bottom(client, tmp_path):
    import numpy as np

    def frames(**params):
        path = download(client, render(client, route="ffmpeg", **params), tmp_path, f"{params}.mp4")
        return np.frombuffer(decoded_frames(path), np.uint8).reshape(-1, 284, 160, 3).astype(float)

    plain, titled = frames(subtitles="0"), frames(subtitles="1")
    diff = np.abs(plain - titled).mean(axis=(0, 2, 3))  # per image row
    assert diff[:200].max() < 2.0 and diff[240:].max() > 10.0
