"""Compressed responses: brotli, zstd or gzip as the client accepts (Content-Encoding, Vary:
Accept-Encoding).

Files (the web build, the avatar; marked with `from_file`) are compressed once per version of the
file (path, size, mtime) and kept in memory; other answers (the API's GLB and JSON) are compressed as
they go, faster; answers waited on with a hand on a slider (`interactive`) in zstd where the client
takes it (as small as brotli 2 here, coded ~2.5x faster and decoded faster). Partial content (206),
streams (server-sent events), media (MP4, PNG) and small answers go as they are. A compressed
answer's ETag becomes weak (the same content, another coding).
"""

from __future__ import annotations

import gzip
import threading
from pathlib import Path

import brotli
import zstandard
from flask import Flask, Response, request

COMPRESSIBLE = frozenset({
    "text/html", "text/css", "text/javascript", "application/javascript", "application/json", "text/csv",
    "text/plain", "image/svg+xml", "model/gltf-binary", "model/gltf+json", "application/octet-stream",
})
MIN_SIZE = 1024  # below this, the coding costs more than it saves
FILE_LEVELS = {"br": 9, "gzip": 9}  # once per file version
LIVE_LEVELS = {"br": 4, "gzip": 6}  # per answer
# Answers someone waits on with a hand on a slider (the editor's /api/edit), the 843 kB animation of
# a 42-row MMS: zstd 1 codes it in ~2 ms (462 kB), brotli 2 in ~5 ms (460 kB), brotli 4 in ~11 ms.
INTERACTIVE_LEVELS = {"zstd": 1, "br": 2, "gzip": 1}
PREFERRED = ("zstd", "br", "gzip")  # on a tie of q-values, the first the answer has levels for
CACHE_FILES = 64


def from_file(response: Response, path: Path | str) -> Response:
    """Mark a send_file answer as the file at `path` (its compressed form is then cached)."""
    response.compress_source = Path(path)  # type: ignore[attr-defined]
    return response


def interactive(response: Response) -> Response:
    """Mark an answer as waited on interactively: coded at the faster levels (INTERACTIVE_LEVELS)."""
    response.compress_levels = INTERACTIVE_LEVELS  # type: ignore[attr-defined]
    return response


def choose(accept_encoding: str, levels: dict[str, int] = LIVE_LEVELS) -> str | None:
    """The coding the client prefers (q-values) among those `levels` has codings for, on a tie the
    first in PREFERRED (zstd only where an answer has a level for it), or None: as it is."""
    order = [c for c in PREFERRED if c in levels]
    best, best_q = None, 0.0
    for part in accept_encoding.split(","):
        name, _, params = part.strip().partition(";")
        q = 1.0
        params = params.strip()
        if params.startswith("q="):
            try:
                q = float(params[2:])
            except ValueError:
                q = 0.0
        name = name.strip().lower()
        if name not in order or q <= 0:
            continue
        if q > best_q or (q == best_q and order.index(name) < order.index(best)):
            best, best_q = name, q
    return best


def encode(data: bytes, coding: str, level: int) -> bytes:
    if coding == "br":
        return brotli.compress(data, quality=level)
    if coding == "zstd":
        return zstandard.ZstdCompressor(level=level).compress(data)
    return gzip.compress(data, compresslevel=level, mtime=0)


class Compression:
    """The app's after_request step (install_compression) and its cache of compressed files."""

    def __init__(self) -> None:
        self._files: dict[tuple, bytes] = {}
        self._lock = threading.Lock()

    def _file(self, path: Path, coding: str) -> bytes | None:
        try:
            st = path.stat()
        except OSError:
            return None
        key = (str(path), st.st_size, st.st_mtime_ns, coding)
        with self._lock:
            hit = self._files.get(key)
        if hit is None:
            hit = encode(path.read_bytes(), coding, FILE_LEVELS[coding])
            with self._lock:
                while len(self._files) >= CACHE_FILES:
                    self._files.pop(next(iter(self._files)))
                self._files[key] = hit
        return hit

    def after_request(self, response: Response) -> Response:
        if response.mimetype not in COMPRESSIBLE:
            return response
        response.vary.add("Accept-Encoding")
        source = getattr(response, "compress_source", None)
        levels = FILE_LEVELS if source is not None else getattr(response, "compress_levels", LIVE_LEVELS)
        coding = choose(request.headers.get("Accept-Encoding", ""), levels)
        if (coding is None or response.status_code != 200 or "Content-Encoding" in response.headers
                or request.method == "HEAD"):
            return response
        if source is not None:
            if (response.content_length or 0) < MIN_SIZE:
                return response
            data = self._file(source, coding)
            if data is None:
                return response
        elif response.is_streamed:
            return response
        else:
            raw = response.get_data()
            if len(raw) < MIN_SIZE:
                return response
            data = encode(raw, coding, levels[coding])
        if source is not None and hasattr(response.response, "close"):
            response.response.close()  # the open file send_file would have streamed
        response.direct_passthrough = False
        response.set_data(data)
        response.headers["Content-Encoding"] = coding
        etag, weak = response.get_etag()
        if etag and not weak:
            response.set_etag(etag, weak=True)
        return response


def install_compression(app: Flask) -> None:
    compression = Compression()
    app.extensions["mms_compression"] = compression
    app.after_request(compression.after_request)
