"""Video jobs on RQ over a real redis-server, rendered by real `mms-player worker` processes (on the
test render page, tests/pages/video_render.html): chunked exports, a worker killed mid-chunk, a
web process restarted mid-export, cancel."""

from __future__ import annotations

import json
import subprocess
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest
from pages.video_media import decoded_frames, ffprobe, page_request, wait_for_job
from pages.video_queue import PAGE, Server, Worker, redis_server, redis_server_exe, survivors

from converter.realize import LEAD_OUT
from server import close_app, create_app
from server.video.spec import frame_count

pytestmark = pytest.mark.e2e
if redis_server_exe() is None:
    pytest.skip("redis-server is not installed (Debian package redis-server; scripts/system-deps.sh)",
                allow_module_level=True)
pytest.importorskip("rq", reason="the [queue] extra (rq, redis) is not installed")

MMS = b"maingloss,duration,transition\nINDEX,0.8,0.2\nNICHT,0.8,0.2\n"  # 2.0 s of rows
SECONDS = 2.0 + LEAD_OUT  # the rows, then the return to rest
SMALL = {"res-x": "160", "res-y": "284", "fps": "10"}
W, H = 160, 284


@pytest.fixture(scope="module")
def redis_url(tmp_path_factory):
    with redis_server(tmp_path_factory.mktemp("redis")) as url:
        yield url


@pytest.fixture()
def queue(redis_url, tmp_path):
    """A clean Redis, a shared work folder, an app (web side) on the queue, and a worker factory."""
    from redis import Redis

    Redis.from_url(redis_url).flushall()
    work = tmp_path / "work"
    work.mkdir()
    app = create_app({"redis_url": redis_url, "work_dir": str(work), "render_page": str(PAGE)})
    workers: list[Worker] = []

    def worker(name: str) -> Worker:
        w = Worker(redis_url, work, name, tmp_path / f"{name}.log")
        workers.append(w)
        return w

    yield app, work, worker
    trees = [pid for w in workers for pid in w.descendants()]
    for w in workers:
        w.stop()
    close_app(app)
    assert not survivors(trees), "processes of the workers survive them"


def _runner(app):
    from server.video.service import runner_of

    return runner_of(app, app.extensions["mms_player"])


def _wait(runner, export_id: str, pred, timeout: float = 120.0) -> dict:
    end = time.time() + timeout
    status = runner.status(export_id)
    while not pred(status):
        assert time.time() < end, f"timed out; last status {status}"
        status = runner.wait(export_id, timeout=0.5, since=status)
    return status


def _finished(s: dict) -> bool:
    return s["state"] in ("done", "failed", "cancelled")


def _export(client, chunks: int) -> dict:
    resp = client.post("/api/video", query_string={**SMALL, "chunks": str(chunks)}, data=MMS,
                       content_type="text/csv")
    assert resp.status_code == 202, resp.get_json()
    return wait_for_job(client, resp.get_json()["id"], timeout=180)


def _framemd5(path: Path) -> list[str]:
    out = subprocess.run(["ffmpeg", "-v", "error", "-i", str(path), "-f", "framemd5", "-"],
                         capture_output=True, text=True, check=True).stdout
    return [line.rsplit(",", 1)[1].strip() for line in out.splitlines() if line and not line.startswith("#")]


def _psnr(a: Path, b: Path) -> float:
    x = np.frombuffer(decoded_frames(a), np.uint8).astype(float)
    y = np.frombuffer(decoded_frames(b), np.uint8).astype(float)
    assert x.shape == y.shape
    mse = np.mean((x - y) ** 2)
    return float("inf") if mse == 0 else 10 * np.log10(255.0 ** 2 / mse)


def _chunk_workers(redis_url: str, export_id: str, n: int) -> set[str]:
    from redis import Redis
    from rq.job import Job

    from server.video.rq_store import chunk_job_id

    r = Redis.from_url(redis_url)
    return {Job.fetch(chunk_job_id(export_id, k), connection=r).latest_result().worker_name for k in range(n)}


def test_four_chunks_on_two_workers_join_to_the_exact_video(queue, redis_url, tmp_path):
    app, work, worker = queue
    client = app.test_client()
    w1, w2 = worker("w1"), worker("w2")
    status = _export(client, 4)
    assert status["state"] == "done", status
    assert [(c["start"], c["end"]) for c in status["chunks"]] == [(0, 6), (6, 12), (12, 18), (18, 25)]
    assert _chunk_workers(redis_url, status["id"], 4) == {"w1", "w2"}  # both took chunks
    two = tmp_path / "two-workers.mp4"
    two.write_bytes(client.get(f"/api/video/{status['id']}/file").data)
    info = ffprobe(two)
    assert info["frames"] == frame_count(SECONDS, 10) == 25
    assert info["duration"] == pytest.approx(SECONDS, abs=1e-3)
    assert "INDEX" in client.get(f"/api/video/{status['id']}/vtt").get_data(as_text=True)
    assert not list(work.glob(".*")), "chunk segments or temp files left in the work folder"

    w2.stop()  # the same chunking on one worker: the same decoded frames
    one_status = _export(client, 4)
    assert _chunk_workers(redis_url, one_status["id"], 4) == {"w1"}
    one = tmp_path / "one-worker.mp4"
    one.write_bytes(client.get(f"/api/video/{one_status['id']}/file").data)
    assert _framemd5(one) == _framemd5(two)

    whole = tmp_path / "unchunked.mp4"
    whole.write_bytes(client.get(f"/api/video/{_export(client, 1)['id']}/file").data)
    assert ffprobe(whole)["frames"] == info["frames"]  # the same video, one chunk
    assert _psnr(two, whole) >= 40.0
    assert w1.proc.poll() is None


def test_a_worker_killed_mid_chunk_has_its_chunk_requeued(queue):
    app, work, worker = queue
    runner = _runner(app)
    victim, other = worker("victim"), worker("other")
    request = page_request(6.0, route="webcodecs", chunks=2, options={"testFrameDelay": 100})  # 2 x 30 frames
    export_id = runner.submit(request)
    status = _wait(runner, export_id, lambda s: all(c["frames_done"] >= 5 for c in s["chunks"]))
    tree = victim.descendants()
    assert tree, "the worker has no browser running"
    victim.kill()
    assert not survivors(tree, grace=15), "the killed worker's Chromium outlived it"
    status = _wait(runner, export_id, _finished, timeout=180)
    assert status["state"] == "done", status
    assert sorted(c["attempts"] for c in status["chunks"]) == [1, 2]  # the killed chunk ran again, alone
    assert ffprobe(runner.file(export_id))["frames"] == 60
    assert other.proc.poll() is None


def test_a_restarted_web_process_still_answers_for_the_export(queue, redis_url):
    _app, work, worker = queue
    worker("w1")
    first = Server(redis_url, work)
    try:
        mms = MMS.replace(b"0.8,0.2", b"4,0.2")  # 8.4 s of rows + the lead-out at 30 fps: 267 frames
        req = urllib.request.Request(f"{first.url}/api/video?res-x=160&res-y=284&fps=30", data=mms,
                                     headers={"Content-Type": "text/csv"}, method="POST")
        with urllib.request.urlopen(req, timeout=60) as resp:
            export_id = json.loads(resp.read())["id"]
        with urllib.request.urlopen(f"{first.url}/api/video/{export_id}", timeout=30) as resp:
            assert json.loads(resp.read())["state"] in ("queued", "running")  # killed mid-export
    finally:
        first.kill()  # mid-export: the worker goes on, the record is in Redis
    second = Server(redis_url, work)
    try:
        with urllib.request.urlopen(f"{second.url}/api/video/{export_id}", timeout=30) as resp:
            assert json.loads(resp.read())["state"] in ("queued", "running", "done")
        end = time.time() + 180
        while True:
            with urllib.request.urlopen(f"{second.url}/api/video/{export_id}", timeout=30) as resp:
                status = json.loads(resp.read())
            if status["state"] in ("done", "failed", "cancelled") or time.time() > end:
                break
            time.sleep(0.3)
        assert status["state"] == "done", status
        with urllib.request.urlopen(f"{second.url}/api/video/{export_id}/file", timeout=30) as resp:
            data = resp.read()
        path = work / "downloaded.bin"
        path.write_bytes(data)
        assert ffprobe(path)["frames"] == frame_count(8.4 + LEAD_OUT, 30) == 267
    finally:
        second.stop()


def test_cancel_stops_every_chunk_and_leaves_no_file(queue, redis_url):
    from redis import Redis
    from rq import Queue
    from rq.registry import StartedJobRegistry

    from server.video.rq_store import QUEUE

    app, work, worker = queue
    runner = _runner(app)
    worker("w1")
    worker("w2")
    # 100 frames of 0.1 s per chunk: a chunk outlasts the other worker's browser start even on a loaded
    # machine, so the cancel meets two chunks in progress and none finished.
    export_id = runner.submit(page_request(40.0, route="ffmpeg", chunks=4, options={"testFrameDelay": 100}))
    _wait(runner, export_id,
          lambda s: sum(0 < c["frames_done"] < c["end"] - c["start"] for c in s["chunks"]) >= 2)
    assert app.test_client().delete(f"/api/video/{export_id}").status_code == 200
    status = runner.status(export_id)
    assert status["state"] == "cancelled"
    started = StartedJobRegistry(queue=Queue(QUEUE, connection=Redis.from_url(redis_url)))
    end = time.time() + 30
    while started.get_job_ids():
        assert time.time() < end, "a chunk kept running after the cancel"
        time.sleep(0.2)
    status = runner.status(export_id)
    assert all(c["state"] == "cancelled" for c in status["chunks"]), status["chunks"]
    assert all(c["frames_done"] < c["end"] - c["start"] for c in status["chunks"])
    assert runner.file(export_id) is None
    assert app.test_client().get(f"/api/video/{export_id}/file").status_code == 404
    assert not list(work.iterdir()), f"files left: {list(work.iterdir())}"


def test_status_of_an_unknown_export_and_a_queue_without_workers(queue):
    app, _work, _worker = queue
    client = app.test_client()
    assert client.get(f"/api/video/{'0' * 32}").status_code == 404
    resp = client.post("/api/video", query_string=SMALL, data=MMS, content_type="text/csv")
    assert resp.status_code == 202
    body = resp.get_json()
    assert body["state"] == "queued" and len(body["chunks"]) == 1  # no worker: the server's choice is 1
    assert client.delete(f"/api/video/{body['id']}").get_json()["state"] == "cancelled"
