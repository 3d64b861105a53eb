"""Hostile requests against a real `mms-player serve` (gunicorn, two worker processes, raw sockets):
no 5xx, every error JSON, slow and idle connections closed, overrunning work killed, memory back."""

from __future__ import annotations

import http.client
import json
import os
import re
import subprocess
import sys
import threading
import time
import urllib.request

import pytest
from hostile import MMS, ROOT, Server, csv_body, hostile_requests, pss_bytes, start_server, stop_server

from server.config import default_work_root

MAX_BYTES = 1_000_000
READ_TIMEOUT = 2.0
KEEPALIVE = 2.0
COMPUTE_TIMEOUT = 3.0
JOB_RATE = 3


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("hostile")
    s = start_server(tmp / "work", tmp / "server.log", {
        "MMS_PLAYER_READ_TIMEOUT": str(READ_TIMEOUT), "MMS_PLAYER_KEEPALIVE": str(KEEPALIVE),
        "MMS_PLAYER_COMPUTE_TIMEOUT": str(COMPUTE_TIMEOUT), "MMS_PLAYER_JOB_RATE": str(JOB_RATE),
        "MMS_PLAYER_MAX_REQUEST_BYTES": str(MAX_BYTES), "MMS_PLAYER_HTTP_WORKERS": "2",
        # above the default, so the overrunning request below is inside every limit and meets the deadline
        "MMS_PLAYER_MAX_OUTPUT_VALUES": "2000000",
    })
    # Warm up: every kind of work, several at once, so the compute workers of both server processes
    # have loaded what they load on first use (the baseline is a served server, not a cold one).
    warm = ["/api/check", "/api/realize?format=glb", "/api/realize?format=gltf", "/api/realize?format=bvh",
            "/api/realize?format=json", "/api/realize?format=paths", "/api/mms/animation"]
    for _ in range(2):
        threads = [threading.Thread(target=s.request, args=("POST", path, MMS, {"Content-Type": "text/csv"}))
                   for path in warm for _ in range(2)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
    time.sleep(1.5)
    s.start_pss = s.pss()
    s.start_each = {p: pss_bytes(p) >> 20 for p in s.pids()}
    yield s
    stop_server(s)


def _fail(server: Server, name: str, reply) -> str:
    return f"{name}: {reply.status} {reply.headers} {reply.body[:300]!r}"


def test_every_hostile_request_gets_a_4xx_json_answer(server):
    failures = []
    for name, payload in hostile_requests(server.port, MAX_BYTES):
        reply = server.exchange(payload, timeout=30)
        if not (400 <= reply.status < 500 and reply.is_json_error
                and reply.headers.get("x-content-type-options") == "nosniff"
                and b"root:" not in reply.body and b"[project]" not in reply.body):
            failures.append(_fail(server, name, reply))
    assert not failures, "\n".join(failures)


def test_named_answers(server):
    def post(path: str, body: bytes = MMS, headers: dict | None = None):
        return server.request("POST", path, body, {"Content-Type": "text/csv", **(headers or {})})

    amp = post("/api/mms/animation?fps=120",
               csv_body(["INDEX,59.85,0.05"] * 10, "maingloss,duration,transition"))
    err = json.loads(amp.body)["errors"][0]
    assert amp.status == 413 and err["field"] == "max_output_values" and amp.seconds < 10, amp
    assert json.loads(post("/api/check?fps=-1").body)["errors"][0]["field"] == "fps"
    assert json.loads(post("/api/realize?fps=1_0").body)["errors"][0]["field"] == "fps"
    tiny = post("/api/video?res-x=16&res-y=16&render-size-pct=1")
    assert tiny.status == 400 and json.loads(tiny.body)["errors"][0]["field"] == "render-size-pct"
    cr = post("/api/check", b"maingloss\r" + b"A\r" * 150_000)
    assert cr.status == 413 and cr.seconds < 5, cr
    evil = post("/api/video", headers={"Origin": "https://evil.example"})
    assert evil.status == 403 and json.loads(evil.body)["errors"][0]["code"] == "origin-not-allowed"
    assert "access-control-allow-origin" not in evil.headers
    # Reading routes stay open to every site (the widget embeds anywhere).
    widget = post("/api/realize", headers={"Origin": "https://evil.example", "Content-Type": "text/plain"})
    assert widget.status == 200 and widget.headers["access-control-allow-origin"] == "*"
    page = server.request("GET", "/")
    if page.status == 200:  # the web build is there
        assert "script-src 'self'" in page.headers["content-security-policy"]
        assert page.headers["x-frame-options"] == "SAMEORIGIN"


def test_oversized_body_is_refused_at_once_and_the_connection_closes(server):
    reply = server.exchange(f"POST /api/check HTTP/1.1\r\nHost: x\r\nContent-Length: {10 * MAX_BYTES}\r\n\r\n"
                            .encode(), wait_close=5)
    assert reply.status == 413 and reply.is_json_error and reply.closed, reply


def test_slow_requests_and_idle_connections_are_closed(server):
    # Slowloris: a header byte every 0.25 s. The server gives up at the read deadline with a 408.
    drip = [b"GET /api/dictionary HTTP/1.1\r\nHost: x\r\n"] + [x for _ in range(40) for x in (0.25, b"X")]
    slow = {}
    thread = threading.Thread(target=lambda: slow.update(r=server.exchange(drip, timeout=20, wait_close=5)))
    thread.start()
    # Meanwhile everyone else is served.
    t0 = time.monotonic()
    assert server.request("POST", "/api/check", MMS, {"Content-Type": "text/csv"}).status == 200
    assert time.monotonic() - t0 < 5
    thread.join()
    assert slow["r"].status == 408 and slow["r"].is_json_error and slow["r"].closed, slow["r"]
    assert slow["r"].seconds < READ_TIMEOUT + 5
    # A declared body that never comes: 408 at the deadline, connection closed.
    body = server.exchange([b"POST /api/check HTTP/1.1\r\nHost: x\r\nContent-Type: text/csv\r\n"
                            b"Content-Length: 100\r\n\r\nmaingloss\n"], timeout=20, wait_close=5)
    assert body.status == 408 and body.is_json_error and body.closed, body
    assert body.seconds < READ_TIMEOUT + 5
    # An idle connection (nothing sent, or nothing more after an answer) is closed.
    conn = http.client.HTTPConnection("127.0.0.1", server.port, timeout=30)
    conn.connect()
    t0 = time.monotonic()
    assert conn.sock.recv(1) == b""
    assert time.monotonic() - t0 < KEEPALIVE + 10
    conn.close()


def test_job_routes_rate_limit_per_client(server):
    # Kept alive, so one server process counts them; from another loopback address than the other tests.
    conn = http.client.HTTPConnection("127.0.0.1", server.port, timeout=30, source_address=("127.0.0.2", 0))
    statuses = []
    for _ in range(JOB_RATE + 1):
        conn.request("POST", "/api/video?fps=abc", MMS, {"Content-Type": "text/csv"})
        resp = conn.getresponse()
        body = resp.read()
        statuses.append(resp.status)
    conn.close()
    assert statuses == [400] * JOB_RATE + [429], statuses
    assert json.loads(body)["errors"][0]["code"] == "rate-limited" and resp.getheader("Retry-After")


def test_overrunning_work_is_killed_at_the_deadline(server):
    # Within every limit, but its animation JSON takes far longer than the compute deadline.
    long = csv_body(["INDEX,28.0"] * 10)
    reply = server.request("POST", "/api/mms/animation?fps=60", long, {"Content-Type": "text/csv"},
                           timeout=60)
    assert reply.status == 503 and json.loads(reply.body)["errors"][0]["code"] == "timeout", reply
    assert reply.seconds < COMPUTE_TIMEOUT + 10
    # The work stopped with the answer: the server is idle, not computing on for minutes.
    time.sleep(0.5)
    cpu0 = server.cpu_seconds()
    time.sleep(2.0)
    assert server.cpu_seconds() - cpu0 < 0.5
    assert server.request("POST", "/api/check", MMS, {"Content-Type": "text/csv"}).status == 200


def test_memory_is_back_after_the_suite(server):
    # Last in this module: after every request above (the forked compute workers included).
    time.sleep(1.0)
    after = server.pss()
    each = {p: pss_bytes(p) >> 20 for p in server.pids()}
    assert after <= 1.10 * server.start_pss, \
        f"{server.start_pss >> 20} -> {after >> 20} MB: {server.start_each} -> {each}"
    assert all(r.status < 500 or json.loads(r.body)["errors"][0]["code"] == "timeout" for r in server.replies)


def test_the_development_server_only_on_request(tmp_path):
    env = {**os.environ, "MMS_PLAYER_WORK_DIR": str(tmp_path)}
    cmd = [sys.executable, "-m", "mms_player.cli", "serve", "--port", "0", "--dev"]
    proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stderr.readline()
        assert "development server" in line, line
        port = re.search(r"127\.0\.0\.1:(\d+)/", line).group(1)
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/api/dictionary", timeout=30) as resp:
            assert resp.status == 200 and "gunicorn" not in resp.headers.get("Server", "")
    finally:
        proc.terminate()
        proc.wait(timeout=30)
        proc.stderr.close()


def test_worker_processes_share_the_masters_video_folder(tmp_path):
    s = start_server(None, tmp_path / "server.log", {"MMS_PLAYER_HTTP_WORKERS": "2"})
    try:
        workers = [p for p in s.pids() if p != s.proc.pid and _is_http_worker(p, s.proc.pid)]
        assert len(workers) == 2
        assert (default_work_root() / f"pid-{s.proc.pid}").is_dir()
        assert not [p for p in workers if (default_work_root() / f"pid-{p}").exists()]
    finally:
        stop_server(s)


def _is_http_worker(pid: int, master: int) -> bool:
    with open(f"/proc/{pid}/stat") as f:
        return int(f.read().rsplit(")", 1)[1].split()[1]) == master
