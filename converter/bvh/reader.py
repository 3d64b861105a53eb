"""Read BVH files into our world: a Skeleton (roles detected), a Motion and the file's BvhFormat.

BVH joints are world-aligned at rest (a joint's rest frame is the file's world axes), so with the axis
change C (file -> glTF) a local rotation converts as C R C^-1 and offsets as C o, times the unit.
The MOTION block is parsed in one numpy call; Euler angles convert in one batched scipy call per
rotation order.
"""

from __future__ import annotations

import functools
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..face import ARKIT_BLENDSHAPES
from ..motion import Motion
from ..quat import quat_mul
from ..rigs import NO_PROFILE, RigProfile, detect_profile
from ..skeleton import Skeleton
from .format import AXIS_VECTORS, UNITS, BvhFormat, rotation_groups

_MOTION_LINE = re.compile(r"^[ \t]*MOTION[ \t]*\r?$", re.MULTILINE)


class BvhError(ValueError):
    """A BVH file that cannot be read: names the file, and the line or field."""


@dataclass(frozen=True, eq=False)
class BvhClip:
    skeleton: Skeleton
    motion: Motion
    format: BvhFormat
    warnings: tuple[str, ...] = ()
    source: str = ""


def read_bvh(
    source: str | Path,
    units: str | float | None = None,
    up: str | None = None,
    left: str | None = None,
    profile: RigProfile | None = None,
    position_mode: str | None = None,
) -> BvhClip:
    """A BVH clip from a file path (str or Path) or from BVH text (a str starting with HIERARCHY).

    units: "m", "cm", "mm", "in" or metres per unit; None = detected from the skeleton's height.
    up / left: the file's axes ("+Y", "+Z", ...); None = detected from the bones' roles.
    profile: the rig profile; None = detected from the joint names.
    position_mode: "absolute" | "additive" for position channels; None = detected.
    """
    text, where = _source_text(source)
    header, motion_text = _split(text, where)
    try:
        names, parents, offsets, channels, ends = _parse_hierarchy(header)
    except _HierarchyError as e:
        raise BvhError(f"{where}{e}") from None
    names, parents, channels, ends = list(names), list(parents), list(channels), list(ends)
    offsets = np.array(offsets, dtype=np.float64)
    frames, frame_time, data_text, data_line = _parse_motion_header(motion_text, where, header.count("\n"))
    width = sum(len(c) for c in channels)
    data = _parse_numbers(data_text, frames, width, where, data_line)

    prof = profile or _detect(tuple(names))
    roles = prof.resolve(names)
    rest_file = _rest_positions(parents, offsets)
    up_axis = up or _detect_up(rest_file, roles, names) or prof.up or "+Y"
    left_axis = left or _detect_left(rest_file, roles, names, up_axis) or prof.left or "+X"
    unit = _unit(units, rest_file, ends, parents, up_axis, prof, where)
    starts = np.cumsum([0] + [len(c) for c in channels])
    mode = position_mode or _detect_position_mode(data, channels, starts, offsets)
    try:
        fmt = BvhFormat(
            names=tuple(names),
            parents=tuple(parents),
            offsets=offsets,
            channels=tuple(channels),
            end_sites=tuple(ends),
            up=up_axis,
            left=left_axis,
            unit=unit,
            position_mode=mode,
            frame_time=frame_time,
            profile=prof.name,
            roles=tuple(roles.items()),
        )
    except ValueError as e:
        raise BvhError(f"{where}: {e}") from None
    skeleton = fmt.skeleton()
    rotations, root_translation, warnings = _convert_frames(data, fmt, starts)
    motion = Motion(
        skeleton=skeleton,
        fps=fps_from_frame_time(frame_time),
        rotations=rotations,
        root_translation=root_translation,
        face=np.zeros((frames, len(ARKIT_BLENDSHAPES))),
    )
    if prof is NO_PROFILE:
        warnings.append(f"{where}: no known rig profile matches these joint names; no roles assigned")
    return BvhClip(skeleton, motion, fmt, tuple(warnings), where)


def peek_bvh(path: str | Path) -> tuple[int, float]:
    """(frames, fps) from a BVH file's MOTION header, reading only as far as 'Frame Time:'."""
    path = Path(path)
    buf = b""
    try:
        with path.open("rb") as f:
            while True:
                i = buf.find(b"Frame Time:")
                if i >= 0 and buf.find(b"\n", i) >= 0:
                    break
                chunk = f.read(1 << 16)
                if not chunk:
                    break
                buf += chunk
    except OSError as e:
        raise BvhError(f"{path}: cannot read BVH file ({e.strerror})") from None
    i = buf.find(b"MOTION")
    if i < 0 or b"HIERARCHY" not in buf[:i]:
        raise BvhError(f"{path}: not a BVH file (no HIERARCHY and MOTION sections)")
    head = buf[:i].decode("utf-8", errors="replace")
    lines = buf[i:].decode("utf-8", errors="replace")
    frames, frame_time, _, _ = _parse_motion_header(lines, str(path), head.count("\n"))
    return frames, fps_from_frame_time(frame_time)


def fps_from_frame_time(frame_time: float) -> float:
    """1 / frame_time, snapped to a whole (or 0.01) rate when the file's rounding explains the rest."""
    fps = 1.0 / frame_time
    for digits in (0, 2):
        snapped = round(fps, digits)
        if snapped > 0 and abs(1.0 / snapped - frame_time) <= 5.1e-7:  # files print 6 decimals
            return float(snapped)
    return fps


# -- text ------------------------------------------------------------------------------------------
def _source_text(source: str | Path) -> tuple[str, str]:
    if isinstance(source, str) and source.lstrip()[:9].upper() == "HIERARCHY":
        return source, "<bvh text>"
    path = Path(source)
    try:
        return path.read_text(encoding="utf-8-sig", errors="replace"), str(path)
    except OSError as e:
        raise BvhError(f"{path}: cannot read BVH file ({e.strerror})") from None


def _split(text: str, where: str) -> tuple[str, str]:
    m = _MOTION_LINE.search(text)  # the line, not the word (a joint may be called MOTION_ROOT)
    if m is None:
        raise BvhError(f"{where}: no MOTION section (is this a BVH file?)")
    head, tail = text[: m.start()], text[m.start() + m.group(0).index("MOTION") + len("MOTION") :]
    if "HIERARCHY" not in head:
        raise BvhError(f"{where}: no HIERARCHY section (is this a BVH file?)")
    return head, tail


class _HierarchyError(Exception):
    """Raised inside the cached parser; read_bvh adds the file name."""


@functools.lru_cache(maxsize=16)  # a pure function of the text: dictionaries repeat one header
def _parse_hierarchy(header: str):
    """Joints in file order (depth first, parents first), their OFFSET, CHANNELS and end sites."""
    where = ""
    tokens: list[tuple[str, int]] = []
    for lineno, line in enumerate(header.splitlines(), start=1):
        tokens.extend((t, lineno) for t in line.split())
    pos = 0

    def take(expected: str | None = None) -> tuple[str, int]:
        nonlocal pos
        if pos >= len(tokens):
            raise _HierarchyError(f"{where}: the HIERARCHY ends early (expected {expected or 'more'})")
        tok, ln = tokens[pos]
        pos += 1
        if expected is not None and tok.upper() != expected.upper():
            raise _HierarchyError(f"{where}, line {ln}: expected {expected!r}, found {tok!r}")
        return tok, ln

    def numbers(k: int) -> list[float]:
        out = []
        for _ in range(k):
            tok, ln = take()
            try:
                out.append(float(tok))
            except ValueError:
                raise _HierarchyError(f"{where}, line {ln}: expected a number, found {tok!r}") from None
        return out

    names: list[str] = []
    parents: list[int] = []
    offsets: list[list[float]] = []
    channels: list[tuple[str, ...]] = []
    ends: list[tuple[int, tuple[float, float, float]]] = []
    valid = {a + k for a in "XYZ" for k in ("position", "rotation")}

    def joint(parent: int) -> None:
        tok, ln = take()
        name = tok
        if name in names:
            raise _HierarchyError(f"{where}, line {ln}: joint name {name!r} is used twice")
        me = len(names)
        names.append(name)
        parents.append(parent)
        take("{")
        take("OFFSET")
        offsets.append(numbers(3))
        take("CHANNELS")
        tok, ln = take()
        if not tok.isdigit():
            raise _HierarchyError(f"{where}, line {ln}: CHANNELS needs a count, found {tok!r}")
        chans = []
        for _ in range(int(tok)):
            c, ln = take()
            key = c[0].upper() + c[1:].lower() if c else c
            if key not in valid:
                raise _HierarchyError(f"{where}, line {ln}: unknown channel {c!r} of joint {name!r}")
            chans.append(key)
        channels.append(tuple(chans))
        while True:
            tok, ln = take()
            up = tok.upper()
            if up == "}":
                return
            if up == "JOINT":
                joint(me)
            elif up == "END":
                if pos < len(tokens) and tokens[pos][0].upper() == "SITE":
                    take()
                take("{")
                take("OFFSET")
                ends.append((me, tuple(numbers(3))))
                take("}")
            else:
                raise _HierarchyError(f"{where}, line {ln}: expected JOINT, End Site or '}}', found {tok!r}")

    take("HIERARCHY")
    take("ROOT")
    joint(-1)
    if pos < len(tokens):
        tok, ln = tokens[pos]
        raise _HierarchyError(f"{where}, line {ln}: only one ROOT is supported, found {tok!r} after it")
    return tuple(names), tuple(parents), tuple(map(tuple, offsets)), tuple(channels), tuple(ends)


def _parse_motion_header(text: str, where: str, header_lines: int) -> tuple[int, float, str, int]:
    lines = text.split("\n", 3)
    if len(lines) < 3:
        raise BvhError(f"{where}: the MOTION section needs 'Frames:' and 'Frame Time:' lines")
    frames_line, time_line = (" ".join(x.split()) for x in lines[1:3])  # any spacing, tabs, CR
    ln = header_lines + 2
    if not frames_line.lower().startswith("frames:"):
        raise BvhError(f"{where}, line {ln}: expected 'Frames: <count>', found {frames_line!r}")
    try:
        frames = int(frames_line.split(":", 1)[1])
    except ValueError:
        raise BvhError(
            f"{where}, line {ln}: the frame count is not a whole number: {frames_line!r}"
        ) from None
    if not time_line.lower().startswith("frame time:"):
        raise BvhError(f"{where}, line {ln + 1}: expected 'Frame Time: <seconds>', found {time_line!r}")
    try:
        frame_time = float(time_line.split(":", 1)[1])
    except ValueError:
        raise BvhError(f"{where}, line {ln + 1}: the frame time is not a number: {time_line!r}") from None
    if frames < 1 or not (frame_time > 0 and math.isfinite(frame_time)):
        raise BvhError(f"{where}, line {ln}: need at least one frame and a positive frame time")
    return frames, frame_time, lines[3] if len(lines) > 3 else "", ln + 2


def _parse_numbers(text: str, frames: int, width: int, where: str, first_line: int) -> np.ndarray:
    try:
        flat = np.fromstring(text, sep=" ")  # one C loop over the whole block (sep mode is not deprecated)
    except ValueError:
        flat = None
    if flat is None or flat.size != frames * width:
        rows = [r for r in text.splitlines() if r.strip()]
        for i, row in enumerate(rows):
            vals = row.split()
            bad = next((v for v in vals if not _is_number(v)), None)
            if bad is not None:
                raise BvhError(f"{where}, line {first_line + i}: not a number: {bad!r}")
            if len(vals) != width:
                raise BvhError(
                    f"{where}, line {first_line + i}: frame {i + 1} has {len(vals)} values, the "
                    f"HIERARCHY declares {width} channels"
                )
        raise BvhError(f"{where}: 'Frames: {frames}' but the MOTION section has {len(rows)} frames")
    if not np.all(np.isfinite(flat)):
        raise BvhError(f"{where}: the MOTION section has non-finite values (nan/inf)")
    return flat.reshape(frames, width)


def _is_number(v: str) -> bool:
    try:
        float(v)
    except ValueError:
        return False
    return True


# -- detection --------------------------------------------------------------------------------------
@functools.lru_cache(maxsize=16)  # pure: clips of one dictionary share their joint names
def _detect(names: tuple[str, ...]) -> RigProfile:
    return detect_profile(names)


def _rest_positions(parents: list[int], offsets: np.ndarray) -> np.ndarray:
    pos = offsets.copy()
    for j in range(1, len(parents)):
        pos[j] = pos[parents[j]] + offsets[j]
    return pos


def _dominant(v: np.ndarray, exclude: str | None = None) -> str | None:
    v = np.array(v, dtype=float)
    if exclude:
        v[int(np.flatnonzero(AXIS_VECTORS[exclude])[0])] = 0.0
    k = int(np.argmax(np.abs(v)))
    if not abs(v[k]) > 0.5 * np.linalg.norm(v) or np.linalg.norm(v) == 0:
        return None
    return ("+" if v[k] > 0 else "-") + "XYZ"[k]


def _pair(rest: np.ndarray, roles: dict, names: list[str], pairs) -> np.ndarray | None:
    idx = {n: i for i, n in enumerate(names)}
    for a, b in pairs:
        if a in roles and b in roles:
            return rest[idx[roles[a]]] - rest[idx[roles[b]]]
    return None


def _detect_up(rest: np.ndarray, roles: dict, names: list[str]) -> str | None:
    v = _pair(
        rest, roles, names, [("head", "hips"), ("neck", "hips"), ("head", "spine"), ("upperChest", "hips")]
    )
    return None if v is None else _dominant(v)


def _detect_left(rest: np.ndarray, roles: dict, names: list[str], up: str) -> str | None:
    pairs = [
        ("left" + s, "right" + s) for s in ("UpperArm", "Shoulder", "UpperLeg", "Hand", "LowerArm", "Foot")
    ]
    v = _pair(rest, roles, names, pairs)
    return None if v is None else _dominant(v, exclude=up)


def _unit(units, rest, ends, parents, up: str, prof: RigProfile, where: str) -> float:
    if units is not None:
        if isinstance(units, str):
            if units not in UNITS:
                raise BvhError(f"{where}: unknown unit {units!r} (use one of {sorted(UNITS)} or a number)")
            return UNITS[units]
        if not float(units) > 0:
            raise BvhError(f"{where}: the unit must be positive metres per file unit, got {units!r}")
        return float(units)
    pts = np.vstack([rest] + [(rest[j] + np.array(o))[None] for j, o in ends])
    height = float(np.ptp(pts @ np.abs(np.array(AXIS_VECTORS[up]))))
    if height <= 0:
        return prof.unit or 1.0
    # A humanoid (or its upper body) is about 1-2 m tall: pick the unit that makes it so.
    cands = (1.0, 0.01, 0.001)
    return min(cands, key=lambda u: abs(math.log10(height * u / 1.3)))


def _detect_position_mode(data: np.ndarray, channels, starts, offsets) -> str:
    """'absolute' when position channels of frame 0 sit at OFFSET (Blender), else 'additive'."""
    d_abs = d_add = 0.0
    for j, chans in enumerate(channels):
        for k, c in enumerate(chans):
            if c.endswith("position"):
                v = data[0, starts[j] + k]
                o = offsets[j, "XYZ".index(c[0])]
                d_abs += abs(v - o)
                d_add += abs(v)
    return "absolute" if d_abs < d_add else "additive"


def euler_to_quat(order: str, degrees: np.ndarray) -> np.ndarray:
    """(N, 4) xyzw of intrinsic Euler angles (N, len(order)) in degrees: R = R_order[0] R_order[1] ...

    Same result as `Rotation.from_euler(order.upper(), ..., degrees=True).as_quat()`; written out
    because scipy 1.17's from_euler costs about 1 us per rotation, which dominated dictionary loading.
    """
    half = np.radians(degrees) * 0.5
    c, s = np.cos(half), np.sin(half)
    q = np.zeros((len(degrees), 4))
    q[:, 3] = 1.0
    for k, axis in enumerate(order.upper()):
        e = np.zeros((len(degrees), 4))  # elementary rotation about one axis
        e[:, "XYZ".index(axis)] = s[:, k]
        e[:, 3] = c[:, k]
        q = quat_mul(q, e)
    return q


# -- frames ---------------------------------------------------------------------------------------
def _convert_frames(data: np.ndarray, fmt: BvhFormat, starts: np.ndarray):
    """Local rotations (T, J, 4) and root translation (T, 3) in our world, and warnings."""
    T, J = data.shape[0], fmt.joint_count
    C = fmt.axis_matrix
    rot = np.zeros((T, J, 4))
    rot[..., 3] = 1.0
    groups = rotation_groups(fmt.channels, starts)
    for order, (joints, cols) in groups.items():
        ang = data[:, np.array(cols)]  # (T, Jg, n)
        q = euler_to_quat(order, ang.reshape(-1, len(order)))
        # C R C^-1 for a rotation C: the same angle about the axis C a, so the vector part maps by C.
        q[:, :3] = q[:, :3] @ C.T
        rot[:, joints] = q.reshape(T, len(joints), 4)

    pos_file = np.broadcast_to(fmt.offsets, (T, J, 3)).copy()
    for j, chans in enumerate(fmt.channels):
        for k, c in enumerate(chans):
            if c.endswith("position"):
                a = "XYZ".index(c[0])
                v = data[:, starts[j] + k]
                pos_file[:, j, a] = v if fmt.position_mode == "absolute" else fmt.offsets[j, a] + v
    root_translation = pos_file[:, 0] @ C.T * fmt.unit
    warnings = []
    moved = np.abs(pos_file[:, 1:] - fmt.offsets[1:]).max(axis=(0, 2)) * fmt.unit if J > 1 else np.zeros(0)
    for j in np.flatnonzero(moved > 1e-4) + 1:
        warnings.append(
            f"joint {fmt.names[j]!r}: its position channels move it by up to {moved[j - 1] * 1000:.2f} mm; "
            "only the root joint's translation is kept"
        )
    return rot, root_translation, warnings
