"""`mms-player render` (on the test render page, via MMS_PLAYER_RENDER_PAGE) and `mms-player serve`."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import urllib.request
from pathlib import Path

import pytest
from pages.video_media import ffprobe

from converter.realize import LEAD_OUT
from mms_player.cli import main

pytestmark = pytest.mark.e2e
ROOT = Path(__file__).resolve().parent.parent
PAGE = Path(__file__).parent / "pages" / "video_render.html"
LEAD_FRAMES = round(LEAD_OUT * 10)  # the return to rest after the last row, at 10 fps


def test_render_writes_mp4_and_vtt(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("MMS_PLAYER_RENDER_PAGE", str(PAGE))
    mms = tmp_path / "two.mms.csv"
    mms.write_text("maingloss,duration,transition\nINDEX,0.5,0.25\nNICHT,0.5,0.25\n")
    out = tmp_path / "out" / "two.mp4"
    code = main(["render", str(mms), "-o", str(out), "--res-x", "160", "--res-y", "284", "--fps", "10",
                 "--subtitles", "--route", "ffmpeg"])
    assert code == 0, capsys.readouterr().err
    info = ffprobe(out)
    frames = 15 + LEAD_FRAMES
    assert (info["codec"], info["width"], info["height"], info["frames"]) == ("h264", 160, 284, frames)
    assert "INDEX" in out.with_suffix(".vtt").read_text()
    assert f"{frames}/{frames} frames" in capsys.readouterr().err


def test_render_in_chunks_on_two_local_browsers(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("MMS_PLAYER_RENDER_PAGE", str(PAGE))
    mms = tmp_path / "two.mms.csv"
    mms.write_text("maingloss,duration,transition\nINDEX,0.5,0.25\nNICHT,0.5,0.25\n")
    out = tmp_path / "two.mp4"
    code = main(["render", str(mms), "-o", str(out), "--res-x", "160", "--res-y", "284", "--fps", "10",
                 "--chunks", "3", "--video-workers", "2"])
    err = capsys.readouterr().err
    assert code == 0, err
    assert ffprobe(out)["frames"] == 15 + LEAD_FRAMES and "3 chunks" in err


def test_render_refuses_a_bad_chunk_count_and_worker_needs_redis(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("MMS_PLAYER_REDIS_URL", raising=False)
    mms = tmp_path / "one.mms.csv"
    mms.write_text("maingloss,duration\nINDEX,1\n")
    assert main(["render", str(mms), "-o", str(tmp_path / "x.mp4"), "--chunks", "1000"]) == 2
    assert "chunks" in capsys.readouterr().err
    assert main(["worker"]) == 2
    assert "--redis" in capsys.readouterr().err


def test_render_reports_mms_errors_with_row_and_column(tmp_path, capsys):
    mms = tmp_path / "bad.mms.csv"
    mms.write_text("maingloss,duration\nINDEX,abc\n")
    assert main(["render", str(mms), "-o", str(tmp_path / "x.mp4")]) == 2
    err = capsys.readouterr().err
    assert "row 1" in err and "column duration" in err
    assert not (tmp_path / "x.mp4").exists()


def test_serve_answers_on_the_port_it_prints(tmp_path):
    env = {**os.environ, "MMS_PLAYER_WORK_DIR": str(tmp_path)}
    cmd = [sys.executable, "-m", "mms_player.cli", "serve", "--port", "0"]
    proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stderr.readline()
        match = re.search(r"http://127\.0\.0\.1:(\d+)/", line)
        assert match, line
        with urllib.request.urlopen(f"http://127.0.0.1:{match.group(1)}/api/dictionary", timeout=30) as resp:
            assert json.loads(resp.read())["count"] > 0
    finally:
        proc.terminate()
        proc.wait(timeout=30)
        proc.stderr.close()
