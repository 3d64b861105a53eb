"""Reading what a request sends: the MMS (raw body or multipart field `file`) and typed query options.

The MMS is always handed to the engine as bytes, never as a str: the reader treats a one-line str as
a file name, and a request must never name a file.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping

from flask import Request

from converter.mms.size import line_count

from .errors import ApiError, problem

MMS_FIELD = "file"
_TRUE = {"1", "true", "yes", "on", ""}
_FALSE = {"0", "false", "no", "off"}
# A number as a query writes it, ASCII only: no `1_0`, no full-width or other Unicode digits, no inf/nan.
_NUMBER = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?", re.ASCII)


def _is_form(request: Request) -> bool:
    """A real form: multipart, or url-encoded carrying a `file`/`mms` field. (Clients such as urllib and
    `curl -d` label a raw CSV body as url-encoded; that body is the MMS itself.)"""
    ctype = (request.mimetype or "").lower()
    if ctype == "multipart/form-data":
        return True
    if ctype == "application/x-www-form-urlencoded":
        request.get_data(cache=True)  # keep the raw body: the form is parsed from the cached copy
        return MMS_FIELD in request.form or "mms" in request.form
    return False


def mms_bytes(request: Request) -> bytes:
    """The MMS of the request: multipart/form field `file` (or `mms`), else the raw body."""
    if _is_form(request):
        upload = request.files.get(MMS_FIELD)
        if upload is not None:
            data = upload.read()
        elif request.form.get(MMS_FIELD) is not None or request.form.get("mms") is not None:
            data = (request.form.get(MMS_FIELD) or request.form.get("mms") or "").encode("utf-8")
        else:
            raise ApiError.one(400, f"no MMS in the form: send it in the field '{MMS_FIELD}'",
                               code="missing-file", field=MMS_FIELD,
                               hint="multipart/form-data with a part named 'file', or the CSV as the body")
    else:
        data = request.get_data(cache=True)
    if not data.strip():
        raise ApiError.one(400, "the MMS is empty", code="empty", field=MMS_FIELD,
                           hint="send the CSV text (header line, then one line per sign)")
    return data


def check_row_limit(data: bytes, max_rows: int) -> None:
    """Cheap pre-check before parsing: more lines than header + max_rows (+ blank slack) is refused."""
    lines = line_count(data)  # as the reader counts them (converter/mms/size.py)
    if lines > 2 * max_rows + 1:  # blank lines are tolerated by the reader; the exact count follows parsing
        raise too_many_rows(lines - 1, max_rows)


def too_many_rows(rows: int, max_rows: int) -> ApiError:
    return ApiError.one(413, f"the MMS has {rows} rows, more than the {max_rows} this server accepts",
                        code="too-many-rows", value=str(rows), hint="split it into shorter MMS files")


class Options:
    """Typed access to query (and form) parameters; each bad value becomes an error naming its field."""

    def __init__(self, values: Mapping[str, str]) -> None:
        self.values = values
        self.errors: list[dict] = []
        self.used: set[str] = set()  # the names the route asked for; any other one is refused

    def get(self, name: str) -> str | None:
        self.used.add(name)
        return self.values.get(name)

    def bad(self, name: str, raw: str, why: str, hint: str) -> None:
        self.errors.append(problem(f"parameter '{name}': {why}", code="bad-parameter", field=name,
                                   value=raw, hint=hint))

    def flag(self, name: str, default: bool = False) -> bool:
        raw = self.get(name)
        if raw is None:
            return default
        low = raw.strip().lower()
        if low in _TRUE:
            return True
        if low in _FALSE:
            return False
        self.bad(name, raw, "not a yes/no value", "use true or false")
        return default

    def number(self, name: str, default: float, lo: float, hi: float) -> float:
        raw = self.get(name)
        if raw is None or raw.strip() == "":
            return default
        value = float(raw) if _NUMBER.fullmatch(raw.strip()) else math.nan
        if not math.isfinite(value) or not lo <= value <= hi:
            self.bad(name, raw, f"must be a number from {lo:g} to {hi:g}", f"e.g. {name}={default:g}")
            return default
        return value

    def integer(self, name: str, default: int, lo: int, hi: int) -> int:
        value = self.number(name, default, lo, hi)
        if value != int(value):
            self.bad(name, self.values.get(name, ""), "must be a whole number", f"e.g. {name}={default}")
            return default
        return int(value)

    def choice(self, name: str, default: str, allowed: tuple[str, ...]) -> str:
        raw = self.get(name)
        if raw is None or raw.strip() == "":
            return default
        value = raw.strip().lower()
        if value not in allowed:
            self.bad(name, raw, f"must be one of {', '.join(allowed)}", f"e.g. {name}={default}")
            return default
        return value

    def raise_if_bad(self) -> None:
        """400 with every bad value, and every parameter the route did not ask for (a typo, or an option
        of another route that would silently do nothing here)."""
        for name in sorted(set(self.values) - self.used):
            self.errors.append(problem(f"parameter '{name}' is not used by this route",
                                       code="unknown-parameter", field=name,
                                       value=str(self.values[name])[:100],
                                       hint="see docs/api.md for the parameters of each route"))
        if self.errors:
            raise ApiError(400, self.errors)


def options_of(request: Request) -> Options:
    """Query parameters, with form fields (multipart uploads) filling in what the query lacks."""
    values: dict[str, str] = {}
    if _is_form(request):
        values.update({k: v for k, v in request.form.items() if k not in (MMS_FIELD, "mms", "rig")})
    values.update(request.args.items())
    return Options(values)
