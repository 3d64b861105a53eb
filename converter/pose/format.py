"""Reading `.pose` files (the pose-format library's binary layout, versions 0.1 and 0.2), numpy only.

Layout (little-endian), as pose-format writes it:

    header   float32 version; uint16 width, height, depth; uint16 component count; per component:
             str name, str point format (e.g. "XYZC"), uint16 points, limbs, colours,
             the point names (str each), limbs (2 x uint16 each), colours (3 x uint16 each)
             (str = uint16 byte length + UTF-8 bytes)
    body     v0.2: float32 fps, uint32 frames, uint16 people;
             v0.1: uint16 fps, uint16 frames (unreliable: inferred from the bytes left), uint16 people
             then float32 data (frames, people, points, dims) and float32 confidence (frames, people, points)

The dims are the point format's letters minus the trailing confidence "C". Confidence 0 means the
point was not tracked in that frame. We read the first person only (sign-language recordings hold one).
Every problem is a `PoseFormatError` naming the file; a file is read whole or not at all.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from pathlib import Path

import numpy as np


class PoseFormatError(ValueError):
    """A file that is not a readable `.pose` file; the message names the file and what is wrong."""


@dataclass(frozen=True)
class PoseComponent:
    name: str
    points: tuple[str, ...]
    point_format: str
    data: np.ndarray  # (T, N, D) float64: D = len(point_format) - 1 (x, y[, z])
    confidence: np.ndarray  # (T, N) float64, 0 = not tracked

    def point_index(self, name: str) -> int:
        return self.points.index(name)


@dataclass(frozen=True)
class PoseFile:
    path: str
    version: float
    width: int
    height: int
    depth: int
    fps: float
    components: dict[str, PoseComponent]

    @property
    def frames(self) -> int:
        return next(iter(self.components.values())).data.shape[0] if self.components else 0

    def component(self, name: str) -> PoseComponent | None:
        return self.components.get(name)


class _Reader:
    def __init__(self, data: bytes, path: str) -> None:
        self.data, self.path, self.offset = data, path, 0

    def fail(self, what: str) -> PoseFormatError:
        return PoseFormatError(f"{self.path}: not a readable .pose file: {what} (at byte {self.offset})")

    def unpack(self, fmt: str) -> tuple:
        s = struct.Struct("<" + fmt)
        if self.offset + s.size > len(self.data):
            raise self.fail("the file ends early (truncated?)")
        out = s.unpack_from(self.data, self.offset)
        self.offset += s.size
        return out

    def string(self) -> str:
        (n,) = self.unpack("H")
        if self.offset + n > len(self.data):
            raise self.fail("the file ends inside a name (truncated?)")
        raw = self.data[self.offset:self.offset + n]
        self.offset += n
        try:
            return raw.decode("utf-8")
        except UnicodeDecodeError:
            raise self.fail("a name is not UTF-8 text") from None

    def floats(self, shape: tuple[int, ...]) -> np.ndarray:
        count = int(np.prod(shape))
        if self.offset + 4 * count > len(self.data):
            raise self.fail(f"the file ends early: {count} numbers announced, "
                            f"{(len(self.data) - self.offset) // 4} present (truncated?)")
        arr = np.frombuffer(self.data, dtype="<f4", count=count, offset=self.offset).reshape(shape)
        self.offset += 4 * count
        return arr.astype(np.float64)


def parse_pose(data: bytes, path: str = "<bytes>") -> PoseFile:
    """A `.pose` file's content -> PoseFile (first person). PoseFormatError naming `path` when bad."""
    r = _Reader(bytes(data), path)
    if len(r.data) < 12:
        raise r.fail(f"only {len(r.data)} bytes")
    (version,) = r.unpack("f")
    v = round(version, 3)
    if v not in (0.1, 0.2):
        raise r.fail(f"unknown version {version!r} (pose-format writes 0.1 or 0.2)")
    width, height, depth = r.unpack("HHH")
    (count,) = r.unpack("H")
    if count == 0:
        raise r.fail("no components")
    heads = []
    for _ in range(count):
        name, fmt = r.string(), r.string()
        n_points, n_limbs, n_colours = r.unpack("HHH")
        points = tuple(r.string() for _ in range(n_points))
        r.unpack(f"{2 * n_limbs}H")
        r.unpack(f"{3 * n_colours}H")
        if len(fmt) < 2 or not fmt.endswith("C"):
            raise r.fail(f"component {name!r} has point format {fmt!r}; expected e.g. 'XYZC'")
        heads.append((name, fmt, points))
    dims = {len(f) - 1 for _, f, _ in heads}
    if len(dims) != 1:
        raise r.fail("components disagree on the number of dimensions")
    D = dims.pop()
    N = sum(len(p) for _, _, p in heads)
    if v == 0.2:
        (fps,) = r.unpack("f")
        (frames,) = r.unpack("I")
        (people,) = r.unpack("H")
    else:
        fps_i, _frames16, people = r.unpack("HHH")
        fps = float(fps_i)
        per_frame = people * N * (D + 1) * 4
        frames = (len(r.data) - r.offset) // per_frame if per_frame else 0
    if not (fps > 0 and np.isfinite(fps)):
        raise r.fail(f"frame rate {fps!r} is not a positive number")
    if people < 1 or frames < 1:
        raise r.fail(f"{frames} frames of {people} people: nothing recorded")
    data_all = r.floats((frames, people, N, D))[:, 0]
    conf_all = r.floats((frames, people, N))[:, 0]
    if not (np.isfinite(data_all).all() and np.isfinite(conf_all).all()):
        raise r.fail("non-finite numbers in the points")
    components: dict[str, PoseComponent] = {}
    start = 0
    for name, fmt, points in heads:
        stop = start + len(points)
        components[name] = PoseComponent(name, points, fmt, data_all[:, start:stop], conf_all[:, start:stop])
        start = stop
    return PoseFile(path, float(version), width, height, depth, float(fps), components)


def read_pose(path: str | Path) -> PoseFile:
    """Read a `.pose` file; PoseFormatError (a ValueError) naming the file when it is not one."""
    p = Path(path)
    try:
        data = p.read_bytes()
    except FileNotFoundError:
        raise PoseFormatError(f"{p}: no such file") from None
    except IsADirectoryError:
        raise PoseFormatError(f"{p}: is a folder, not a .pose file") from None
    except OSError as exc:
        raise PoseFormatError(f"{p}: cannot read: {exc.strerror or exc}") from None
    return parse_pose(data, str(p))
