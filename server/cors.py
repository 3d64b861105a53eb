"""CORS: reading routes are open to every origin (the widget embeds anywhere and calls us from there);
the job routes (POST /api/video, DELETE /api/video/<id>) answer only origins named in
`allowed_origins` (server/guard.py refuses the others before any work)."""

from __future__ import annotations

from flask import Flask, Response, request

ALLOW_METHODS = "GET, POST, DELETE, OPTIONS"
READ_METHODS = "GET, POST, OPTIONS"
ALLOW_HEADERS = "Content-Type, Accept, Range"
JOB_HEADERS = "Content-Type, Accept, Authorization, X-API-Key"
EXPOSE_HEADERS = "Content-Disposition, Content-Length, Location, X-MMS-Warnings, X-MMS-Avatar, Retry-After"


def origins_of(text: str) -> list[str]:
    return [o.strip().rstrip("/") for o in text.split(",") if o.strip()]


def is_job_route(method: str, path: str) -> bool:
    """Requests that start or stop minutes of rendering (a preflight asks about the method to come)."""
    if method == "OPTIONS":
        method = request.headers.get("Access-Control-Request-Method", "").upper()
    return path.startswith("/api/video") and method in ("POST", "DELETE")


def install_cors(app: Flask, origins: str, job_origins: str) -> None:
    readers = origins_of(origins)
    jobs = origins_of(job_origins)

    @app.after_request
    def _cors(resp: Response) -> Response:
        origin = request.headers.get("Origin")
        job = is_job_route(request.method, request.path)
        allowed = jobs if job else readers
        if "*" in allowed:
            resp.headers["Access-Control-Allow-Origin"] = "*"
        elif origin and origin in allowed:
            resp.headers["Access-Control-Allow-Origin"] = origin
            resp.headers.add("Vary", "Origin")
        else:
            return resp
        resp.headers["Access-Control-Expose-Headers"] = EXPOSE_HEADERS
        if request.method == "OPTIONS":
            resp.headers["Access-Control-Allow-Methods"] = ALLOW_METHODS if job else READ_METHODS
            resp.headers["Access-Control-Allow-Headers"] = JOB_HEADERS if job else ALLOW_HEADERS
            resp.headers["Access-Control-Max-Age"] = "600"
        return resp
