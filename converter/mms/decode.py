"""Turn what the user gave (a path, text or bytes) into text, or say why it cannot be read."""

from __future__ import annotations

import os
from pathlib import Path

from .diagnostics import Diagnostic, error, warning

MAX_BYTES = 32 * 1024 * 1024  # an MMS of a million rows is about 100 MB; 32 MB is already huge
_PATH_SUFFIXES = (".csv", ".txt", ".tsv", ".mms")


def looks_like_path(text: str) -> bool:
    """A str is a path when it is one line naming an existing file or ending like an MMS file name."""
    if "\n" in text or "\r" in text or len(text) > 4096:
        return False
    stripped = text.strip()
    if not stripped:
        return False
    try:
        if os.path.isfile(stripped):
            return True
    except (OSError, ValueError):
        return False
    return stripped.lower().endswith(_PATH_SUFFIXES) and "," not in stripped and ";" not in stripped


def load_source(source: str | bytes | os.PathLike) -> tuple[str | None, str, list[Diagnostic]]:
    """-> (text or None, a name for messages, diagnostics)."""
    if isinstance(source, (bytes, bytearray, memoryview)):
        text, diags = decode_bytes(bytes(source))
        return text, "<bytes>", diags
    if isinstance(source, str) and not looks_like_path(source):
        return source.lstrip("\ufeff"), "<text>", []
    path = Path(os.fspath(source).strip() if isinstance(source, str) else os.fspath(source))
    try:
        size = path.stat().st_size
        if path.is_dir():
            return None, str(path), [error("file", "is a folder, not an MMS file", value=str(path),
                                           hint="give the path of a .mms.csv file")]
        if size > MAX_BYTES:
            return None, str(path), [_too_big(size)]
        data = path.read_bytes()
    except FileNotFoundError:
        return None, str(path), [error("file", "no such file", value=str(path),
                                       hint="check the path and the file name")]
    except (OSError, ValueError) as exc:
        return None, str(path), [error("file", f"cannot read the file ({exc.__class__.__name__})",
                                       value=str(path), hint="check the path and its permissions")]
    text, diags = decode_bytes(data)
    return text, str(path), diags


def _too_big(size: int) -> Diagnostic:
    return error("too-big", f"the input has {size} bytes, more than the {MAX_BYTES} allowed",
                 hint="split the MMS into smaller files")


def decode_bytes(data: bytes) -> tuple[str | None, list[Diagnostic]]:
    """UTF-8 (BOM or not), UTF-16 with a BOM, else Windows-1252 with a warning; binary is an error."""
    if len(data) > MAX_BYTES:
        return None, [_too_big(len(data))]
    if data.startswith((b"\xff\xfe", b"\xfe\xff")):
        try:
            return data.decode("utf-16").lstrip("\ufeff"), []
        except UnicodeDecodeError:
            pass
    if b"\x00" in data:
        return None, [error("not-text", "the input is not text (it contains NUL bytes)",
                            hint="save the table as CSV (comma- or semicolon-separated text)")]
    try:
        return data.decode("utf-8-sig"), []
    except UnicodeDecodeError as exc:
        bad_at = exc.start
    try:
        text = data.decode("cp1252")
    except UnicodeDecodeError:
        return None, [error("not-text", f"the input is neither UTF-8 nor Windows-1252 text "
                                        f"(undecodable byte at offset {bad_at})",
                            hint="save the table as CSV in UTF-8")]
    line = data[:bad_at].count(b"\n") + 1
    return text, [warning("encoding", "the input is not UTF-8; it was read as Windows-1252",
                          line=line, hint="save the table as CSV in UTF-8")]
