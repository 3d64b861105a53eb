"""Just enough ISO-BMFF (MP4) reading for the export: the video track's frame count and duration, and
fixed creation/modification times so the same MMS gives the same bytes.

Boxes: 32-bit size + 4-byte type (size 1: a 64-bit size follows; size 0: to the end of the file).
mvhd, tkhd and mdhd start with version (1 byte) + flags (3 bytes), then the two times, 32-bit in
version 0 and 64-bit in version 1.
"""

from __future__ import annotations

import struct
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

_CONTAINERS = {b"moov", b"trak", b"mdia", b"minf", b"stbl", b"edts"}
_TIMED = {b"mvhd", b"tkhd", b"mdhd"}


class Mp4Error(ValueError):
    """Not an MP4 this module can read."""


@dataclass(frozen=True)
class Box:
    type: bytes
    start: int  # offset of the box header
    body: int  # offset of the box content
    end: int


def _boxes(data: bytes | memoryview, start: int, end: int) -> Iterator[Box]:
    pos = start
    while pos + 8 <= end:
        size, kind = struct.unpack_from(">I4s", data, pos)
        body = pos + 8
        if size == 1:
            if pos + 16 > end:
                raise Mp4Error("truncated 64-bit box header")
            size = struct.unpack_from(">Q", data, pos + 8)[0]
            body = pos + 16
        elif size == 0:
            size = end - pos
        if size < body - pos or pos + size > end:
            raise Mp4Error(f"box {kind!r} at {pos} runs past its parent")
        yield Box(kind, pos, body, pos + size)
        pos += size


def _walk(data, start: int, end: int) -> Iterator[tuple[tuple[bytes, ...], Box]]:
    """Every box with its path of types from the top, depth first."""
    stack = [((), start, end)]
    while stack:
        path, s, e = stack.pop()
        children = list(_boxes(data, s, e))
        for box in reversed(children):
            if box.type in _CONTAINERS:
                stack.append(((*path, box.type), box.body, box.end))
        for box in children:
            yield (*path, box.type), box


def _moov(f) -> tuple[int, bytes]:
    """(offset, bytes) of the top-level moov box, read without loading the media data."""
    f.seek(0, 2)
    size = f.tell()
    pos = 0
    while pos + 8 <= size:
        f.seek(pos)
        head = f.read(16)
        box_size, kind = struct.unpack_from(">I4s", head, 0)
        if box_size == 1:
            box_size = struct.unpack_from(">Q", head, 8)[0]
        elif box_size == 0:
            box_size = size - pos
        if box_size < 8:
            raise Mp4Error(f"bad box size at {pos}")
        if kind == b"moov":
            f.seek(pos)
            return pos, f.read(box_size)
        pos += box_size
    raise Mp4Error("no moov box (not a finished MP4)")


@dataclass(frozen=True)
class VideoTrack:
    frames: int
    timescale: int
    duration_units: int  # the media duration (mdhd), in timescale units
    width: int
    height: int

    @property
    def duration(self) -> float:
        return self.duration_units / self.timescale if self.timescale else 0.0


def video_track(path: Path) -> VideoTrack:
    """The first video track's sample count (stsz), timescale, media duration (mdhd) and size (tkhd)."""
    with open(path, "rb") as f:
        _, moov = _moov(f)
    top = next(_boxes(moov, 0, len(moov)))
    tracks: list[dict] = []
    for where, box in _walk(moov, top.body, top.end):
        if where == (b"trak", b"tkhd"):
            tracks.append({})
            version = moov[box.body]
            off = box.body + (88 if version == 1 else 76)
            w, h = struct.unpack_from(">II", moov, off)
            tracks[-1]["size"] = (w >> 16, h >> 16)
        elif tracks and where == (b"trak", b"mdia", b"mdhd"):
            version = moov[box.body]
            if version == 1:
                scale, duration = struct.unpack_from(">IQ", moov, box.body + 20)
            else:
                scale, duration = struct.unpack_from(">II", moov, box.body + 12)
            tracks[-1]["time"] = (scale, duration)
        elif tracks and where == (b"trak", b"mdia", b"hdlr"):
            tracks[-1]["handler"] = bytes(moov[box.body + 8:box.body + 12])
        elif tracks and where[-1] == b"stsz":
            tracks[-1]["frames"] = struct.unpack_from(">I", moov, box.body + 8)[0]
    for t in tracks:
        if t.get("handler") == b"vide" and "time" in t and "frames" in t:
            return VideoTrack(t["frames"], t["time"][0], t["time"][1], *t.get("size", (0, 0)))
    raise Mp4Error("no video track")


def fix_times(path: Path, seconds_since_1904: int = 0) -> None:
    """Set the creation and modification times of mvhd, every tkhd and mdhd to one value, in place.

    An encoder writes the wall clock there, so two exports of one MMS would differ in those bytes;
    ffmpeg writes 0 when no creation time is given, and so do we (the value comes from the input).
    """
    with open(path, "r+b") as f:
        offset, moov = _moov(f)
        top = next(_boxes(moov, 0, len(moov)))
        for _where, box in _walk(moov, top.body, top.end):
            if box.type not in _TIMED:
                continue
            version = moov[box.body]
            if version == 1:
                f.seek(offset + box.body + 4)
                f.write(struct.pack(">QQ", seconds_since_1904, seconds_since_1904))
            else:
                f.seek(offset + box.body + 4)
                f.write(struct.pack(">II", seconds_since_1904 & 0xFFFFFFFF, seconds_since_1904 & 0xFFFFFFFF))
