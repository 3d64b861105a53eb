"""A browser that dies under a video job: the job is retried on a fresh browser (or fails), no partial
file is reported done, and no Chromium process outlives the runner."""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest
from pages.video_media import ffprobe, page_request
from pages.video_queue import survivors as _survivors

from server import close_app, create_app
from server.video.browsers import browser_processes
from server.video.jobs import InProcessRunner

pytestmark = pytest.mark.e2e
PAGE = Path(__file__).parent / "pages" / "video_render.html"
DURATION = 6.2  # seconds: the 6 s sign of the old MMS here with its 0.2 s transition


@pytest.fixture()
def app(tmp_path):
    app = create_app({"work_dir": str(tmp_path / "video"), "render_page": str(PAGE)})
    yield app
    close_app(app)


def _wait(runner, job_id, pred, timeout=60.0):
    end = time.time() + timeout
    status = runner.status(job_id)
    while not pred(status) and time.time() < end:
        status = runner.wait(job_id, timeout=0.5, since=status)
    return status


@pytest.mark.parametrize("retries, expected", [(1, "done"), (0, "failed")])
def test_killed_browser_retries_or_fails_cleanly(app, tmp_path, retries, expected):
    work = tmp_path / "jobs"
    runner = InProcessRunner(app, work, workers=1, retries=retries)
    request = page_request(DURATION, route="webcodecs")
    try:
        job_id = runner.submit(request)
        _wait(runner, job_id, lambda s: s["frames_done"] >= 5)
        session = runner.sessions[0]
        victims = session.pids()
        assert victims, "the job's browser was not found"
        session.kill()
        status = _wait(runner, job_id, lambda s: s["state"] in ("done", "failed", "cancelled"))
        assert status["state"] == expected, status
        assert status["attempts"] == retries + 1
        assert not _survivors(victims), "processes of the killed browser survive"
        assert not list(work.glob("*.part")) and not list(work.glob(".*.part"))
        if expected == "done":
            info = ffprobe(runner.file(job_id))
            assert info["frames"] == status["frames_total"] == 62
        else:
            assert runner.file(job_id) is None and not list(work.glob("*.mp4"))
            assert "browser died" in status["error"]
    finally:
        markers = [s.marker for s in runner.sessions]
        runner.close()
    leftover = _survivors([pid for m in markers for pid in browser_processes(m)])
    assert not leftover, f"orphan Chromium processes: {leftover}"


def test_start_cleans_the_work_dir(tmp_path):
    work = tmp_path / "video"
    work.mkdir()
    stale = [work / "0123.mp4", work / ".0123.1.mp4.part", work / "0123.vtt"]
    for path in stale:
        path.write_bytes(b"partial")
    keep = work / "notes.txt"
    keep.write_text("not ours")
    app = create_app({"work_dir": str(work)})
    close_app(app)
    assert not any(p.exists() for p in stale) and keep.exists()
    assert os.access(work, os.W_OK)


def test_close_cancels_waiting_and_running_jobs(app, tmp_path):
    runner = InProcessRunner(app, tmp_path / "jobs", workers=1)
    request = page_request(DURATION, route="ffmpeg")
    ids = [runner.submit(request) for _ in range(3)]
    _wait(runner, ids[0], lambda s: s["frames_done"] > 0)
    markers = [s.marker for s in runner.sessions]
    runner.close()
    states = [runner.status(i)["state"] for i in ids]
    assert states == ["cancelled"] * 3
    assert not list((tmp_path / "jobs").glob("*.mp4"))
    assert not _survivors([pid for m in markers for pid in browser_processes(m)])


def test_hung_page_is_killed_at_the_deadline(app, tmp_path, monkeypatch):
    import server.video.segments as segments

    monkeypatch.setattr(segments, "KILL_GRACE", 0.5)
    runner = InProcessRunner(app, tmp_path / "jobs", workers=1, timeout=3.0, retries=1)
    request = page_request(6.0, route="webcodecs", options={"testHangAfter": 0.5})
    try:
        job_id = runner.submit(request)
        status = _wait(runner, job_id, lambda s: s["state"] in ("done", "failed", "cancelled"), timeout=30)
        assert status["state"] == "failed" and "longer than 3 s" in status["error"], status
        assert status["attempts"] == 1 and runner.file(job_id) is None
    finally:
        markers = [s.marker for s in runner.sessions]
        runner.close()
    assert not _survivors([pid for m in markers for pid in browser_processes(m)])


def test_two_workers_render_in_parallel_on_their_own_browsers(app, tmp_path):
    runner = InProcessRunner(app, tmp_path / "jobs", workers=2)
    request = page_request(1.5, route="ffmpeg")
    try:
        ids = [runner.submit(request) for _ in range(4)]
        states = [_wait(runner, i, lambda s: s["state"] in ("done", "failed"))["state"] for i in ids]
        assert states == ["done"] * 4
        assert len(runner.sessions) == 2 and all(s.launches <= 1 for s in runner.sessions)  # reused
        assert all(ffprobe(runner.file(i))["frames"] == 15 for i in ids)
    finally:
        runner.close()


def test_default_work_dir_is_per_process_and_dead_ones_go(tmp_path, monkeypatch):
    import server.config

    root = tmp_path / "root"
    dead, alive = root / "pid-999999999", root / f"pid-{os.getppid()}"
    for folder in (dead, alive):
        folder.mkdir(parents=True)
        (folder / "x.mp4").write_bytes(b"old")
    monkeypatch.setattr(server.config, "default_work_root", lambda: root)
    app = create_app()
    try:
        mine = app.extensions["mms_player"].config.work_path
    finally:
        close_app(app)
    assert mine == root / f"pid-{os.getpid()}" and mine.is_dir()
    assert not dead.exists() and (alive / "x.mp4").exists()


def test_one_export_in_chunks_on_two_local_browsers(app, tmp_path):
    """--video-workers 2 without Redis: the chunks of one export render at once, each on its browser."""
    runner = InProcessRunner(app, tmp_path / "jobs", workers=2)
    try:
        job_id = runner.submit(page_request(3.0, route="webcodecs", options={"testFrameDelay": 20}))
        status = _wait(runner, job_id, lambda s: s["state"] in ("done", "failed", "cancelled"))
        assert status["state"] == "done" and len(status["chunks"]) == 1  # 3 s: the server's choice is 1
        job_id = runner.submit(page_request(3.0, route="webcodecs", chunks=2, options={"testFrameDelay": 20}))
        both = _wait(runner, job_id, lambda s: all(c["state"] == "running" for c in s["chunks"])
                     or s["state"] in ("done", "failed"))
        assert both["state"] == "running", "the two chunks did not run at the same time"
        status = _wait(runner, job_id, lambda s: s["state"] in ("done", "failed", "cancelled"))
        assert status["state"] == "done" and ffprobe(runner.file(job_id))["frames"] == 30
        assert len(runner.sessions) == 2 and all(s.launches == 1 for s in runner.sessions)
        assert not list((tmp_path / "jobs").glob(".*")), "chunk segments left behind"
    finally:
        runner.close()


def test_a_retried_chunk_starts_its_progress_over(app, tmp_path):
    runner = InProcessRunner(app, tmp_path / "jobs", workers=1, retries=1)
    try:
        job_id = runner.submit(page_request(DURATION, route="webcodecs"))
        _wait(runner, job_id, lambda s: s["frames_done"] >= 20)
        runner.sessions[0].kill()
        seen = _wait(runner, job_id, lambda s: s["attempts"] == 2 or s["state"] in ("done", "failed"))
        assert seen["frames_done"] < 20, seen  # not the first attempt's count carried over
        assert _wait(runner, job_id, lambda s: s["state"] in ("done", "failed"))["state"] == "done"
    finally:
        runner.close()


def test_web_processes_sharing_a_work_dir_see_each_others_jobs(tmp_path):
    """Two apps on one work folder (as gunicorn workers): status, cancel and files of a job the other runs."""
    work = tmp_path / "shared"
    a = create_app({"work_dir": str(work), "render_page": str(PAGE)})
    b = create_app({"work_dir": str(work), "render_page": str(PAGE)})
    try:
        from server.video.service import runner_of

        run_a, run_b = runner_of(a, a.extensions["mms_player"]), runner_of(b, b.extensions["mms_player"])
        done_id = run_a.submit(page_request(1.0, route="ffmpeg"))
        _wait(run_a, done_id, lambda s: s["state"] == "done")
        assert b.test_client().get(f"/api/video/{done_id}").get_json()["state"] == "done"
        assert b.test_client().get(f"/api/video/{done_id}/file").status_code == 200
        long_id = run_a.submit(page_request(DURATION, route="webcodecs", options={"testFrameDelay": 50}))
        _wait(run_a, long_id, lambda s: s["frames_done"] > 0)
        assert b.test_client().get(f"/api/video/{long_id}").get_json()["state"] == "running"
        assert b.test_client().delete(f"/api/video/{long_id}").get_json()["cancel_requested"] is True
        assert _wait(run_a, long_id, lambda s: s["state"] != "running")["state"] == "cancelled"
        assert run_b.status(long_id)["state"] == "cancelled"
        assert not list(work.glob(f"{long_id}.mp4"))
    finally:
        close_app(a)
        close_app(b)


def test_webcodecs_exports_are_byte_identical(app, tmp_path):
    runner = InProcessRunner(app, tmp_path / "jobs", workers=1)
    try:
        blobs = []
        for _ in range(2):
            job_id = runner.submit(page_request(1.0, route="webcodecs"))
            assert _wait(runner, job_id, lambda s: s["state"] in ("done", "failed"))["state"] == "done"
            blobs.append(runner.file(job_id).read_bytes())
        assert blobs[0] == blobs[1]
    finally:
        runner.close()
