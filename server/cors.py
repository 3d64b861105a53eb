"""CORS for the API and the assets: the widget embeds on other origins, so they must be able to call us."""

from __future__ import annotations

from flask import Flask, Response, request

ALLOW_METHODS = "GET, POST, DELETE, OPTIONS"
ALLOW_HEADERS = "Content-Type, Accept, Range"
EXPOSE_HEADERS = "Content-Disposition, Content-Length, Location, X-MMS-Warnings, X-MMS-Avatar"


def install_cors(app: Flask, origins: str) -> None:
    allowed = [o.strip() for o in origins.split(",") if o.strip()]

    @app.after_request
    def _cors(resp: Response) -> Response:
        origin = request.headers.get("Origin")
        if "*" in allowed:
            resp.headers["Access-Control-Allow-Origin"] = "*"
        elif origin and origin in allowed:
            resp.headers["Access-Control-Allow-Origin"] = origin
            resp.headers.add("Vary", "Origin")
        else:
            return resp
        resp.headers["Access-Control-Expose-Headers"] = EXPOSE_HEADERS
        if request.method == "OPTIONS":
            resp.headers["Access-Control-Allow-Methods"] = ALLOW_METHODS
            resp.headers["Access-Control-Allow-Headers"] = ALLOW_HEADERS
            resp.headers["Access-Control-Max-Age"] = "600"
        return resp
