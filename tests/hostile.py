"""Hostile HTTP requests against a real `mms-player serve` (tests/test_server_hostile.py,
bench/bench_hostile.py).

Raw sockets, so malformed and slow requests are sent exactly as written; the server's process tree is
read from /proc (memory as PSS, so pages its forked workers share are counted once).
"""

from __future__ import annotations

import json
import os
import re
import select
import socket
import subprocess
import sys
import time
import urllib.request
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MMS = b"maingloss,duration\nINDEX,1.0\n"


@dataclass
class Reply:
    status: int
    headers: dict[str, str]
    body: bytes
    closed: bool | None = None  # the server closed the connection after the answer (None: not asked)
    seconds: float = 0.0

    @property
    def is_json_error(self) -> bool:
        if not self.headers.get("content-type", "").startswith("application/json"):
            return False
        try:
            errors = json.loads(self.body)["errors"]
        except (ValueError, KeyError, TypeError):
            return False
        return isinstance(errors, list) and bool(errors) and all("message" in e for e in errors)


@dataclass
class Server:
    port: int
    proc: subprocess.Popen
    log: Path
    replies: list[Reply] = field(default_factory=list)

    def exchange(self, payload: bytes | list, timeout: float = 15.0, wait_close: float = 0.0,
                 source: str = "127.0.0.1") -> Reply:
        """Send `payload` (bytes, or a list of bytes and float pauses) and read one answer. With
        `wait_close`, wait that long for the server to close the connection after the answer."""
        t0 = time.monotonic()
        sock = socket.create_connection(("127.0.0.1", self.port), timeout=timeout, source_address=(source, 0))
        try:
            for part in payload if isinstance(payload, list) else [payload]:
                if isinstance(part, float | int):
                    time.sleep(part)
                    continue
                if select.select([sock], [], [], 0)[0]:  # answered already (e.g. 408): stop sending
                    break
                try:
                    sock.sendall(part)
                except OSError:  # the server answered and closed meanwhile: read what it said
                    break
            reply = _read_reply(sock, t0 + timeout)
            if wait_close:
                reply.closed = _closed_within(sock, wait_close)
        finally:
            sock.close()
        reply.seconds = time.monotonic() - t0
        self.replies.append(reply)
        return reply

    def request(self, method: str, path: str, body: bytes = b"", headers: dict | None = None,
                **kwargs) -> Reply:
        head = {"Host": f"127.0.0.1:{self.port}", "Content-Length": str(len(body)), **(headers or {})}
        lines = "".join(f"{k}: {v}\r\n" for k, v in head.items())
        return self.exchange(f"{method} {path} HTTP/1.1\r\n{lines}\r\n".encode("latin-1") + body, **kwargs)

    def pids(self) -> list[int]:
        return tree(self.proc.pid)

    def pss(self) -> int:
        return sum(pss_bytes(p) for p in self.pids())

    def cpu_seconds(self) -> float:
        return sum(cpu_seconds(p) for p in self.pids())


def _read_reply(sock: socket.socket, deadline: float) -> Reply:
    data = b""
    while b"\r\n\r\n" not in data:
        chunk = _recv(sock, deadline)
        if not chunk:
            raise AssertionError(f"connection closed without an answer (got {data[:200]!r})")
        data += chunk
    head, _, rest = data.partition(b"\r\n\r\n")
    lines = head.decode("latin-1").split("\r\n")
    status = int(lines[0].split()[1])
    headers: dict[str, str] = {}
    for line in lines[1:]:
        k, _, v = line.partition(":")
        headers[k.strip().lower()] = v.strip()
    chunked = "chunked" in headers.get("transfer-encoding", "")
    length = None if chunked else int(headers.get("content-length", "0"))
    while length is not None and len(rest) < length:
        chunk = _recv(sock, deadline)
        if not chunk:
            break
        rest += chunk
    return Reply(status, headers, rest if length is None else rest[:length])


def _recv(sock: socket.socket, deadline: float) -> bytes:
    sock.settimeout(max(0.01, deadline - time.monotonic()))
    try:
        return sock.recv(65536)
    except ConnectionResetError:
        return b""


def _closed_within(sock: socket.socket, seconds: float) -> bool:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        sock.settimeout(max(0.01, end - time.monotonic()))
        try:
            if not sock.recv(65536):
                return True
        except TimeoutError:
            return False
        except OSError:
            return True
    return False


def tree(root: int) -> list[int]:
    """`root` and every descendant, from /proc."""
    children: dict[int, list[int]] = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as f:
                    ppid = int(f.read().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            children.setdefault(ppid, []).append(int(entry))
    out, todo = [], [root]
    while todo:
        pid = todo.pop()
        out.append(pid)
        todo.extend(children.get(pid, []))
    return out


def pss_bytes(pid: int) -> int:
    try:
        with open(f"/proc/{pid}/smaps_rollup") as f:
            for line in f:
                if line.startswith("Pss:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return 0


def cpu_seconds(pid: int) -> float:
    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return 0.0


def start_server(work_dir: Path | None, log: Path, env: dict[str, str] | None = None) -> Server:
    """`mms-player serve --port 0` (the production server) with `env` settings; ready to answer.
    `work_dir` None: the server's default video folder."""
    environ = {**os.environ, **(env or {})}
    environ.pop("MMS_PLAYER_WORK_DIR", None)
    if work_dir is not None:
        environ["MMS_PLAYER_WORK_DIR"] = str(work_dir)
    out = open(log, "w")  # noqa: SIM115 - the server's log for the test's failure message
    proc = subprocess.Popen([sys.executable, "-m", "mms_player.cli", "serve", "--port", "0"], cwd=ROOT,
                            env=environ, stderr=out, stdout=out)
    end = time.monotonic() + 60
    port = None
    while time.monotonic() < end and proc.poll() is None:
        match = re.search(r"http://127\.0\.0\.1:(\d+)/", log.read_text())
        if match:
            port = int(match.group(1))
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/api/dictionary", timeout=5) as r:
                    if r.status == 200:
                        return Server(port, proc, log)
            except OSError:
                pass
        time.sleep(0.2)
    proc.kill()
    raise AssertionError(f"the server did not start (port {port}): {log.read_text()[-2000:]}")


def stop_server(server: Server) -> None:
    server.proc.terminate()
    try:
        server.proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        server.proc.kill()
        server.proc.wait(timeout=10)


def csv_body(rows: list[str], header: str = "maingloss,duration") -> bytes:
    return ("\n".join([header, *rows]) + "\n").encode("utf-8")


FORM = "multipart/form-data; boundary=x"


def part(name: str, value: bytes) -> bytes:
    """One part of a multipart body with the boundary `x`."""
    return f"--x\r\nContent-Disposition: form-data; name={name}\r\n\r\n".encode() + value + b"\r\n"


def hostile_requests(port: int, max_bytes: int) -> list[tuple[str, bytes | list]]:
    """(name, raw request) pairs: each must get a 4xx JSON answer, never a 5xx."""
    host = f"Host: 127.0.0.1:{port}\r\n"

    def post(path: str, body: bytes, extra: str = "", ctype: str = "text/csv") -> bytes:
        return (f"POST {path} HTTP/1.1\r\n{host}Content-Type: {ctype}\r\nContent-Length: {len(body)}\r\n"
                f"{extra}\r\n").encode("latin-1") + body

    def get(path: str, extra: str = "") -> bytes:
        return f"GET {path} HTTP/1.1\r\n{host}{extra}\r\n".encode("latin-1")

    amplification = csv_body(["INDEX,59.85,0.05"] * 10, "maingloss,duration,transition")
    cr_only = b"maingloss\r" + b"A\r" * 150_000
    columns = (",".join(["maingloss"] + [f"c{i}" for i in range(100_000)]) + "\nINDEX\n").encode()
    commas = b"maingloss,duration\nINDEX,1" + b"," * 700_000 + b"\n"
    big = b"maingloss\n" + b"INDEX\n" * (max_bytes // 6 + 10)
    chunked_big = b"".join(b"%x\r\n%s\r\n" % (60_000, b"x" * 60_000) for _ in range(max_bytes // 60_000 + 2))
    return [
        # size
        ("oversized body", post("/api/check", big)),
        ("oversized declared, never sent", (f"POST /api/check HTTP/1.1\r\n{host}Content-Type: text/csv\r\n"
                                            f"Content-Length: {10 * max_bytes}\r\n\r\n").encode()),
        ("oversized chunked body", (f"POST /api/check HTTP/1.1\r\n{host}Content-Type: text/csv\r\n"
                                    "Transfer-Encoding: chunked\r\n\r\n").encode()
         + chunked_big + b"0\r\n\r\n"),
        ("CR-only line ends", post("/api/check", cr_only)),
        ("100,000 columns", post("/api/check", columns)),
        ("700,000 commas on one line", post("/api/realize", commas)),
        ("amplification: animation JSON", post("/api/mms/animation?fps=120", amplification)),
        ("amplification: realize bvh", post("/api/realize?format=bvh&fps=120", amplification)),
        ("amplification: paths", post("/api/realize?format=paths&fps=120", amplification)),
        ("24-hour plan", post("/api/realize", csv_body(["INDEX,0,1", "INDEX,86000,86001"],
                                                       "maingloss,framestart,frameend"))),
        ("tiny duration", post("/api/realize", csv_body(["INDEX,1e-17"]))),
        # parameters
        ("ignored parameter", post("/api/check?fps=-1", MMS)),
        ("format traversal", post("/api/realize?format=../../etc/passwd", MMS)),
        ("format traversal on check", post("/api/check?format=../../etc/passwd", MMS)),
        ("underscore digits", post("/api/realize?fps=1_0", MMS)),
        ("full-width digits", post("/api/realize?fps=%EF%BC%91%EF%BC%90", MMS)),
        ("nan fps", post("/api/realize?fps=nan", MMS)),
        ("huge fps", post("/api/realize?fps=1e400", MMS)),
        ("video below 16 px", post("/api/video?res-x=16&res-y=16&render-size-pct=1", MMS)),
        # traversal
        ("dot-dot path", get("/../../etc/passwd")),
        ("encoded dot-dot", get("/%2e%2e/%2e%2e/etc/passwd")),
        ("encoded slash in assets", get("/assets/..%2f..%2f..%2fetc%2fpasswd")),
        ("export traversal", get("/export/..%2F..%2Fpyproject.toml")),
        ("gloss traversal", get("/api/dictionary/..%2F..%2F..%2Fetc%2Fpasswd")),
        ("job id traversal", get("/api/video/..%2F..%2Fetc/file")),
        ("absolute URI", get("http://evil.example/etc/passwd")),
        # method confusion
        ("PUT on check", post("/api/check", MMS).replace(b"POST", b"PUT", 1)),
        ("GET on realize", get("/api/realize")),
        ("DELETE on realize", get("/api/realize").replace(b"GET", b"DELETE", 1)),
        ("PATCH on a page", get("/").replace(b"GET", b"PATCH", 1)),
        ("TRACE", get("/").replace(b"GET", b"TRACE", 1)),
        ("unknown method", get("/").replace(b"GET", b"BREW", 1)),
        ("lower-case method", get("/api/dictionary").replace(b"GET", b"get", 1)),
        ("POST with a text/plain body from another site", post("/api/video", MMS, "Origin: https://evil.example\r\n",
                                                              "text/plain")),
        ("DELETE a job from another site", get("/api/video/" + "0" * 32, "Origin: https://evil.example\r\n")
         .replace(b"GET", b"DELETE", 1)),
        # framing and headers
        ("duplicate Content-Length", (f"POST /api/check HTTP/1.1\r\n{host}Content-Length: {len(MMS)}\r\n"
                                      f"Content-Length: {len(MMS) + 1}\r\n\r\n").encode() + MMS),
        ("Transfer-Encoding with Content-Length", (f"POST /api/check HTTP/1.1\r\n{host}Content-Length: 5\r\n"
                                                   "Transfer-Encoding: chunked\r\n\r\n").encode()
         + b"%x\r\n%s\r\n0\r\n\r\n" % (len(MMS), MMS)),
        ("bad chunk size", (f"POST /api/check HTTP/1.1\r\n{host}Content-Type: text/csv\r\n"
                            "Transfer-Encoding: chunked\r\n\r\nzz\r\nabc\r\n0\r\n\r\n").encode()),
        ("URI too long", get("/api/dictionary?" + "a" * 20_000)),
        ("header too long", get("/", "X-Long: " + "a" * 20_000 + "\r\n")),
        ("too many headers", get("/", "".join(f"X-H{i}: {i}\r\n" for i in range(300)))),
        ("garbage request line", b"GARBAGE\r\n\r\n"),
        ("bad HTTP version", b"GET / HTTP/9.9\r\n" + host.encode() + b"\r\n"),
        ("NUL in a header", get("/", "X-A: a\x00b\r\n")),
        ("CR-only request line ends", b"GET / HTTP/1.1\r" + host.encode().replace(b"\r\n", b"\r") + b"\r"),
        ("obsolete line folding", get("/", "X-A: a\r\n b\r\n")),
        ("space before colon", get("/", "X-A : b\r\n")),
        ("negative Content-Length", f"POST /api/check HTTP/1.1\r\n{host}Content-Length: -5\r\n\r\n"
         .encode()),
        ("non-numeric Content-Length", f"POST /api/check HTTP/1.1\r\n{host}Content-Length: 1e3\r\n\r\n"
         .encode()),
        ("not UTF-8 MMS", post("/api/check", b"\xff\xfe\x00m\x00a\xc3\x28\xa0\xa1")),
        ("binary MMS", post("/api/check", bytes(range(256)) * 20)),
        ("empty body", post("/api/realize", b"")),
        ("multipart without file", post("/api/realize", part("a", b"1") + b"--x--\r\n", ctype=FORM)),
        ("multipart, too many parts", post("/api/check", b"".join(part(f"p{i}", b"1") for i in range(200))
                                           + b"--x--\r\n", ctype=FORM)),
        ("bad avatar rig", post("/api/realize", part("file", MMS) + part("rig", b'{"nodes": 5}')
                                + b"--x--\r\n", ctype=FORM)),
    ]
