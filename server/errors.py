"""API errors as values: every 4xx/5xx answer is JSON {"errors": [diagnostic-like dicts]}, never a trace."""

from __future__ import annotations

import logging

from flask import Flask, jsonify, request
from werkzeug.exceptions import HTTPException

from converter.limits import LimitExceeded

log = logging.getLogger(__name__)


def problem(message: str, *, code: str, field: str | None = None, value: object = None,
            hint: str | None = None, row: int | None = None, column: str | None = None) -> dict:
    """One error in the shape of the engine's Diagnostic.to_dict() (row/column null when not about a cell)."""
    out = {"severity": "error", "code": code, "row": row, "line": None if row is None else row + 1,
           "column": column, "value": value, "message": message, "hint": hint}
    if field is not None:
        out["field"] = field
    return out


class SlowClient(Exception):  # noqa: N818 - a condition of the client, not a server error
    """The request did not arrive within the server's read deadline (server/http_server.py)."""


class ApiError(Exception):
    """Raised by route code; answered as `status` with the given error dicts."""

    def __init__(self, status: int, errors: list[dict], warnings: list[dict] | None = None) -> None:
        super().__init__(errors[0]["message"] if errors else f"HTTP {status}")
        self.status = status
        self.errors = errors
        self.warnings = warnings or []
        self.headers: dict[str, str] = {}

    @classmethod
    def one(cls, status: int, message: str, **kwargs) -> ApiError:
        return cls(status, [problem(message, **kwargs)])


def limit_error(exc: LimitExceeded) -> ApiError:
    """The engine's LimitExceeded as a 413 naming the limit (field = the limit's name)."""
    return ApiError.one(413, exc.message, code="limit-exceeded", field=exc.name,
                        value=f"{_number(exc.actual)} (limit {_number(exc.limit)})", hint=exc.hint)


def _number(x: float) -> str:
    return str(int(x)) if float(x).is_integer() else f"{x:g}"


CLOSE_AFTER = (408, 413, 414, 431)  # the client may still be sending: the connection is not reused


def install_error_handlers(app: Flask) -> None:
    @app.after_request
    def _close_after(resp):
        if resp.status_code in CLOSE_AFTER:
            resp.headers["Connection"] = "close"
        return resp

    @app.errorhandler(ApiError)
    def _api_error(exc: ApiError):
        body = {"errors": exc.errors}
        if exc.warnings:
            body["warnings"] = exc.warnings
        return jsonify(body), exc.status, exc.headers

    @app.errorhandler(LimitExceeded)
    def _limit(exc: LimitExceeded):
        return _api_error(limit_error(exc))

    @app.errorhandler(HTTPException)
    def _http_error(exc: HTTPException):
        if exc.code == 413:
            message = f"request too large (limit {app.config['MAX_CONTENT_LENGTH']} bytes)"
        else:
            message = exc.description or exc.name
        response = jsonify({"errors": [problem(message, code=f"http-{exc.code}")]})
        response.status_code = exc.code or 500
        if exc.code == 405 and exc.valid_methods:
            response.headers["Allow"] = ", ".join(exc.valid_methods)
        return response

    @app.errorhandler(SlowClient)
    def _slow_client(exc: SlowClient):
        # The body did not arrive within the read deadline (server/http_server.py): the client's fault.
        response = jsonify({"errors": [problem("the request was not received in time", code="http-408",
                                               hint="send the whole request at once")]})
        response.status_code = 408
        return response

    @app.errorhandler(Exception)
    def _unexpected(exc: Exception):
        # Logged for the operator; the client gets no stack trace.
        log.exception("unexpected error on %s %s", request.method, request.path)
        return jsonify({"errors": [problem("internal server error", code="internal")]}), 500
