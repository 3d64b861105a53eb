"""Who may start and cancel video jobs (minutes of CPU each), and the security headers of every answer.

Job routes (POST /api/video, DELETE /api/video/<id>), checked before any work:
- a browser request (it carries `Origin`) must come from this server's own origin or one named in
  `allowed_origins`; anything else is 403 - this also stops the `text/plain` POSTs a page on any site
  can send without a preflight;
- with `api_key` set, the key must come as `Authorization: Bearer <key>` or `X-API-Key: <key>` (401);
- each client (its address) may start `job_rate` jobs per `job_rate_window` seconds (429 + Retry-After).
Reading routes (check, realise, the dictionary, job status and files) stay open to every origin.
"""

from __future__ import annotations

import hmac
import threading
import time
from collections import deque

from flask import Flask, Response, request

from .config import ServerConfig
from .cors import is_job_route, origins_of
from .errors import ApiError

# The editor page: its own scripts only (no inline script, no eval); WebAssembly may be compiled
# ('wasm-unsafe-eval' allows wasm only, not JS eval): three.js's meshopt decoder unpacks the web avatar's
# mesh with it. Styles may be inline (the player builds <style> elements); three.js loads embedded
# textures from blob:/data: URLs.
EDITOR_CSP = ("default-src 'self'; script-src 'self' 'wasm-unsafe-eval'; style-src 'self' 'unsafe-inline'; "
              "img-src 'self' data: blob:; media-src 'self' blob:; connect-src 'self' data: blob:; "
              "worker-src 'self' blob:; font-src 'self' data:; object-src 'none'; base-uri 'none'; "
              "form-action 'self'; frame-ancestors 'self'")
HTML_PAGES = ("/", "/index.html")


class RateLimiter:
    """At most `limit` events per `window` seconds per key (a sliding window; memory per active key)."""

    def __init__(self, limit: int, window: float, max_keys: int = 10_000) -> None:
        self.limit, self.window, self.max_keys = limit, window, max_keys
        self._seen: dict[str, deque[float]] = {}
        self._lock = threading.Lock()

    def hit(self, key: str) -> float:
        """Count one event for `key`: 0 when allowed, else the seconds until the next is."""
        now = time.monotonic()
        with self._lock:
            times = self._seen.get(key)
            if times is None:
                if len(self._seen) >= self.max_keys:
                    self._forget(now)
                times = self._seen.setdefault(key, deque())
            while times and now - times[0] >= self.window:
                times.popleft()
            if len(times) >= self.limit:
                return max(0.1, self.window - (now - times[0]))
            times.append(now)
            return 0.0

    def _forget(self, now: float) -> None:
        for key in [k for k, t in self._seen.items() if not t or now - t[-1] >= self.window]:
            del self._seen[key]
        if len(self._seen) >= self.max_keys:  # still full of active clients: the oldest go
            for key in sorted(self._seen, key=lambda k: self._seen[k][-1])[: self.max_keys // 10]:
                del self._seen[key]


def _same_origin(origin: str) -> bool:
    return origin.rstrip("/") == f"{request.scheme}://{request.host}"


def _key_of_request() -> str | None:
    auth = request.headers.get("Authorization", "")
    if auth[:7].lower() == "bearer ":
        return auth[7:].strip()
    return request.headers.get("X-API-Key")


def install_guard(app: Flask, config: ServerConfig) -> None:
    allowed = origins_of(config.allowed_origins)
    limiter = RateLimiter(config.job_rate, config.job_rate_window) if config.job_rate > 0 else None

    @app.before_request
    def _guard_jobs() -> None:
        if request.method == "OPTIONS" or not is_job_route(request.method, request.path):
            return
        origin = request.headers.get("Origin")
        if origin is not None and not _same_origin(origin) and "*" not in allowed and origin not in allowed:
            raise ApiError.one(403, "video jobs are not accepted from this origin", code="origin-not-allowed",
                               value=origin[:200], hint="the server's MMS_PLAYER_ALLOWED_ORIGINS names the "
                               "sites that may start video jobs")
        if config.api_key:
            given = _key_of_request() or ""
            if not hmac.compare_digest(given.encode("utf-8", "replace"), config.api_key.encode("utf-8")):
                raise ApiError.one(401, "video jobs need this server's API key", code="api-key",
                                   hint="send it as 'Authorization: Bearer <key>' or 'X-API-Key: <key>'")
        if limiter is not None and request.method == "POST":
            wait = limiter.hit(request.remote_addr or "?")
            if wait:
                err = ApiError.one(429, f"too many video jobs from this client (at most {config.job_rate} "
                                        f"per {config.job_rate_window:g} s)", code="rate-limited",
                                   hint=f"try again in {wait:.0f} s")
                err.headers = {"Retry-After": str(int(wait) + 1)}
                raise err

    @app.after_request
    def _security_headers(resp: Response) -> Response:
        resp.headers["X-Content-Type-Options"] = "nosniff"
        if request.path in HTML_PAGES and resp.mimetype == "text/html":
            resp.headers["Content-Security-Policy"] = EDITOR_CSP
            resp.headers["X-Frame-Options"] = "SAMEORIGIN"
        elif resp.mimetype == "text/html":  # other pages of the build (render.html): not framed elsewhere
            resp.headers["Content-Security-Policy"] = "frame-ancestors 'self'"
            resp.headers["X-Frame-Options"] = "SAMEORIGIN"
        return resp
