"""The production HTTP server of `mms-player serve`: gunicorn, a few processes with threads each.

What it adds to gunicorn's threaded worker:
- a read deadline: the whole request (headers and body) must arrive within `read_timeout` seconds, or
  the client gets a 408 and the connection closes (a slowloris or a declared but unsent body holds a
  thread for at most that long); gunicorn itself closes idle connections after `keepalive` seconds and
  refuses duplicate Content-Length and Transfer-Encoding with Content-Length;
- errors gunicorn answers itself (400, 414, 431, ...) are JSON like every API error;
- an answer that says `Connection: close` (the app does so after 408/413) really closes the connection,
  so an oversized body is not read on.
Every process of one server shares one video work folder: the master's pid names it (server/config.py).
"""

from __future__ import annotations

import json
import os
import socket
import sys
import time
from collections.abc import Callable

from flask import Flask, jsonify
from gunicorn import util as gunicorn_util
from gunicorn.app.base import BaseApplication
from gunicorn.http.errors import NoMoreData, ParseException
from gunicorn.workers.gthread import ThreadWorker

from .config import SERVER_PID_ENV
from .errors import SlowClient, problem
from .memory import trim

SEND_TIMEOUT = 60.0  # seconds one send may block on a client that does not read


class DeadlineSocket:
    """A client socket whose reads share one deadline per request (writes get their own timeout)."""

    def __init__(self, sock: socket.socket) -> None:
        self._sock = sock
        self.deadline: float | None = None
        self.close_after = False

    def __getattr__(self, name: str):
        return getattr(self._sock, name)

    def start(self, seconds: float) -> None:
        self.deadline = time.monotonic() + seconds
        self.close_after = False

    def _arm(self) -> None:
        if self.deadline is None:
            return
        left = self.deadline - time.monotonic()
        if left <= 0:
            raise SlowClient("the request was not received in time")
        self._sock.settimeout(left)

    def recv(self, *args):
        self._arm()
        try:
            return self._sock.recv(*args)
        except TimeoutError:
            if self.deadline is None:
                raise
            raise SlowClient("the request was not received in time") from None

    def recv_into(self, *args):
        self._arm()
        try:
            return self._sock.recv_into(*args)
        except TimeoutError:
            if self.deadline is None:
                raise
            raise SlowClient("the request was not received in time") from None

    def _send_mode(self) -> None:
        if self.deadline is not None or self._sock.gettimeout() not in (None, 0.0):
            self._sock.settimeout(SEND_TIMEOUT)

    def send(self, *args):
        self._send_mode()
        return self._sock.send(*args)

    def sendall(self, *args):
        self._send_mode()
        return self._sock.sendall(*args)

    def sendfile(self, *args, **kwargs):
        self._send_mode()
        return self._sock.sendfile(*args, **kwargs)


def _json_error(sock, status_int: int, reason: str, mesg: str) -> None:
    """gunicorn's own error answers (malformed requests, 414, 431) as the API's JSON errors."""
    body = json.dumps({"errors": [problem(mesg or reason, code=f"http-{status_int}")]}).encode("utf-8")
    head = (f"HTTP/1.1 {status_int} {reason}\r\nConnection: close\r\nContent-Type: application/json\r\n"
            f"X-Content-Type-Options: nosniff\r\nContent-Length: {len(body)}\r\n\r\n").encode("latin-1")
    gunicorn_util.write_nonblock(sock, head + body)


gunicorn_util.write_error = _json_error  # the worker's error pages go through this one function


def _closing(app: Callable) -> Callable:
    """WSGI wrapper: an answer with `Connection: close` marks its connection to be closed after it."""
    def wrapped(environ, start_response):
        sock = environ.get("gunicorn.socket")

        def start(status, headers, exc_info=None):
            if isinstance(sock, DeadlineSocket) and any(
                    k.lower() == "connection" and v.lower() == "close" for k, v in headers):
                sock.close_after = True
            return start_response(status, headers, exc_info)

        return app(environ, start)

    return wrapped


def install_body_errors(app: Flask) -> Flask:
    """A body that breaks HTTP framing while the app reads it (a bad chunk, a connection cut short) is
    the client's 400, not an application error."""
    @app.errorhandler(ParseException)
    @app.errorhandler(NoMoreData)
    def _bad_body(exc: Exception):
        response = jsonify({"errors": [problem(f"malformed request body: {exc}", code="http-400")]})
        response.status_code = 400
        response.headers["Connection"] = "close"
        return response

    return app


class Worker(ThreadWorker):
    read_timeout = 30.0  # set by serve() in the master; the forked workers inherit it

    def load_wsgi(self) -> None:
        super().load_wsgi()
        self.wsgi = _closing(self.wsgi)

    def handle(self, conn):
        if not isinstance(conn.sock, DeadlineSocket):
            conn.sock = DeadlineSocket(conn.sock)
        conn.sock.start(self.read_timeout)
        try:
            return super().handle(conn)
        finally:
            conn.sock.deadline = None  # the drain and the graceful close have their own bounds
            trim(min_interval=1.0)  # request bodies and answers of up to MBs: not held after

    def _keepalive_after(self, conn, keepalive):
        if isinstance(conn.sock, DeadlineSocket) and conn.sock.close_after:
            return False
        return super()._keepalive_after(conn, keepalive)

    def handle_error(self, req, client, addr, exc):
        if isinstance(exc, SlowClient):
            self.log.info("closing a connection from %s: %s", (addr or ("?",))[0], exc)
            try:
                _json_error(client, 408, "Request Timeout", str(exc))
            except OSError:
                pass
            return
        super().handle_error(req, client, addr, exc)


class _Application(BaseApplication):
    def __init__(self, factory: Callable, options: dict) -> None:
        self.factory = factory
        self.options = options
        super().__init__()

    def load_config(self) -> None:
        for key, value in self.options.items():
            self.cfg.set(key, value)

    def load(self):
        app = install_body_errors(self.factory())
        app.extensions["mms_player"].compute.start()  # forked now, before this process has threads
        return app


def listen(host: str, port: int) -> socket.socket:
    """A listening socket (port 0: any free one), made here so the port is known before serving."""
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    sock.bind((host, port))
    sock.listen(128)
    sock.set_inheritable(True)
    return sock


def serve(factory: Callable, sock: socket.socket, *, workers: int, threads: int, read_timeout: float,
          keepalive: float) -> None:
    """Run gunicorn on `sock` until SIGINT/SIGTERM; `factory()` makes the app in each worker process."""
    os.environ[SERVER_PID_ENV] = str(os.getpid())  # the workers' shared video folder (server/config.py)
    Worker.read_timeout = read_timeout
    options = {
        "bind": [f"fd://{sock.fileno()}"],
        "worker_class": f"{__name__}.Worker",
        "workers": max(1, workers),
        "threads": max(1, threads),
        "keepalive": max(1, round(keepalive)),
        "timeout": 120,  # a worker process whose main loop is stuck this long is replaced
        "graceful_timeout": 10,
        "limit_request_line": 8190,
        "limit_request_fields": 100,
        "limit_request_field_size": 8190,
        "accesslog": None,
        "errorlog": "-",
        "loglevel": "warning",
        "proc_name": "mms-player",
    }
    sys.argv = sys.argv[:1]  # gunicorn reads its own options from the command line otherwise
    _Application(factory, options).run()
