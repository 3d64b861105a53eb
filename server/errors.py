"""API errors as values: every 4xx/5xx answer is JSON {"errors": [diagnostic-like dicts]}, never a trace."""

from __future__ import annotations

import logging

from flask import Flask, jsonify, request
from werkzeug.exceptions import HTTPException

log = logging.getLogger(__name__)


def problem(message: str, *, code: str, field: str | None = None, value: object = None,
            hint: str | None = None, row: int | None = None, column: str | None = None) -> dict:
    """One error in the shape of the engine's Diagnostic.to_dict() (row/column null when not about a cell)."""
    out = {"severity": "error", "code": code, "row": row, "line": None if row is None else row + 1,
           "column": column, "value": value, "message": message, "hint": hint}
    if field is not None:
        out["field"] = field
    return out


class ApiError(Exception):
    """Raised by route code; answered as `status` with the given error dicts."""

    def __init__(self, status: int, errors: list[dict], warnings: list[dict] | None = None) -> None:
        super().__init__(errors[0]["message"] if errors else f"HTTP {status}")
        self.status = status
        self.errors = errors
        self.warnings = warnings or []

    @classmethod
    def one(cls, status: int, message: str, **kwargs) -> ApiError:
        return cls(status, [problem(message, **kwargs)])


def install_error_handlers(app: Flask) -> None:
    @app.errorhandler(ApiError)
    def _api_error(exc: ApiError):
        body = {"errors": exc.errors}
        if exc.warnings:
            body["warnings"] = exc.warnings
        return jsonify(body), exc.status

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

    @app.errorhandler(Exception)
    def _unexpected(exc: Exception):
        # Logged for the operator; the client gets no stack trace.
        log.exception("unexpected error on %s %s", request.method, request.path)
        return jsonify({"errors": [problem("internal server error", code="internal")]}), 500
