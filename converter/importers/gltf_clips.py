"""glTF / GLB / VRM Animation (.vrma) files as sign clips, read with pygltflib.

One clip per animation of a file (a file with one animation is one clip named after the file; with
several, each is named by its animation's name). Channels are sampled at a fixed rate (60 fps unless
asked) from the first key to the last: LINEAR rotations are slerped, STEP holds, CUBICSPLINE uses the
Hermite curve. Rotations land on the joints of the file's skeleton (converter/importers/gltf_nodes.py);
a translation of the root joint, or of the joint below it that the file moves (a Mixamo or VRM hips),
becomes the motion's root translation; other translations and all scales are not kept (warned).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pygltflib as gl

from ..face import ARKIT_BLENDSHAPES
from ..motion import Motion
from ..quat import quat_rotate, slerp
from ..rigs import RigProfile
from .gltf_nodes import GltfError, GltfSkeleton, gltf_skeleton

SUFFIXES = (".glb", ".gltf", ".vrma")
_DTYPES = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
_WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}
_NORM = {5120: 127.0, 5121: 255.0, 5122: 32767.0, 5123: 65535.0}


@dataclass(frozen=True, eq=False)
class GltfClip:
    name: str  # the animation's name (or the file's stem)
    source: Path
    motion: Motion
    warnings: tuple[str, ...] = ()


def load_gltf(path: Path) -> gl.GLTF2:
    """A parsed glTF with its buffers in memory (GLB chunk, data URIs or .bin files beside it)."""
    try:  # by content, not suffix: .vrma files are GLB
        with open(path, "rb") as f:
            binary = f.read(4) == b"glTF"
        gltf = gl.GLTF2().load_binary(str(path)) if binary else gl.GLTF2().load_json(str(path))
    except Exception as e:  # noqa: BLE001 - pygltflib raises many kinds on bad input
        raise GltfError(f"{path}: not a readable glTF/GLB file ({type(e).__name__}: {e})") from None
    if gltf is None or gltf.asset is None:
        raise GltfError(f"{path}: not a glTF/GLB file")
    if not str(gltf.asset.version or "").startswith("2"):
        raise GltfError(f"{path}: glTF version {gltf.asset.version!r}; only glTF 2.0 is read")
    try:
        with warnings.catch_warnings():  # pygltflib warns that a .bin beside the file is now "orphaned"
            warnings.simplefilter("ignore")
            gltf.convert_buffers(gl.BufferFormat.BINARYBLOB)
    except Exception as e:  # noqa: BLE001
        raise GltfError(f"{path}: cannot read its buffers ({e})") from None
    return gltf


def read_accessor(gltf: gl.GLTF2, index: int, where: str) -> np.ndarray:
    """An accessor as float64 (count, width), normalised integers scaled, strides and sparse applied."""
    try:
        acc = gltf.accessors[index]
    except (IndexError, TypeError):
        raise GltfError(f"{where}: accessor {index} does not exist") from None
    width, dtype = _WIDTH[acc.type], np.dtype(_DTYPES[acc.componentType])
    out = np.zeros((acc.count, width))
    blob = gltf.binary_blob() or b""
    if acc.bufferView is not None:
        view = gltf.bufferViews[acc.bufferView]
        start = (view.byteOffset or 0) + (acc.byteOffset or 0)
        stride = view.byteStride or width * dtype.itemsize
        need = start + stride * (acc.count - 1) + width * dtype.itemsize if acc.count else start
        if need > len(blob):
            raise GltfError(f"{where}: accessor {index} reaches past the end of its buffer")
        raw = np.lib.stride_tricks.as_strided(
            np.frombuffer(blob, dtype=np.uint8, count=need - start, offset=start),
            shape=(acc.count, width * dtype.itemsize), strides=(stride, 1))
        out = np.ascontiguousarray(raw).view(dtype).reshape(acc.count, width).astype(np.float64)
    if acc.sparse is not None and acc.sparse.count:
        sp = acc.sparse
        iview, vview = gltf.bufferViews[sp.indices.bufferView], gltf.bufferViews[sp.values.bufferView]
        idx = np.frombuffer(blob, _DTYPES[sp.indices.componentType], sp.count,
                            (iview.byteOffset or 0) + (sp.indices.byteOffset or 0))
        vals = np.frombuffer(blob, dtype, sp.count * width,
                             (vview.byteOffset or 0) + (sp.values.byteOffset or 0))
        out[idx.astype(np.int64)] = vals.reshape(sp.count, width)
    if acc.normalized and acc.componentType in _NORM:
        out = np.maximum(out / _NORM[acc.componentType], -1.0)
    return out


def _sample(times: np.ndarray, values: np.ndarray, mode: str, at: np.ndarray, rotation: bool) -> np.ndarray:
    """A sampler's output at times `at` (clamped to its keys)."""
    if mode == "CUBICSPLINE":
        vin, val, vout = values[0::3], values[1::3], values[2::3]
    else:
        val = values
    if len(times) == 1:
        return np.repeat(val[:1], len(at), axis=0)
    k = np.clip(np.searchsorted(times, at, side="right") - 1, 0, len(times) - 2)
    dt = times[k + 1] - times[k]
    u = np.clip((at - times[k]) / np.where(dt > 0, dt, 1), 0, 1)
    if mode == "STEP":
        return val[np.where(at >= times[k + 1], k + 1, k)]
    if mode == "CUBICSPLINE":
        u2, u3 = u * u, u * u * u
        h = [2 * u3 - 3 * u2 + 1, u3 - 2 * u2 + u, -2 * u3 + 3 * u2, u3 - u2]
        out = (h[0][:, None] * val[k] + (h[1] * dt)[:, None] * vout[k] + h[2][:, None] * val[k + 1]
               + (h[3] * dt)[:, None] * vin[k + 1])
        return out / np.linalg.norm(out, axis=1, keepdims=True) if rotation else out
    if rotation:
        return slerp(val[k], val[k + 1], u)
    return val[k] + u[:, None] * (val[k + 1] - val[k])


def clips_from_gltf(path: Path, fps: float = 60.0, profile: RigProfile | None = None) -> list[GltfClip]:
    """Every animation of the file as a clip on the file's skeleton. GltfError naming the file when it
    has no animation, or one that cannot be read."""
    path = Path(path)
    gltf = load_gltf(path)
    anims = gltf.animations or []
    if not anims:
        raise GltfError(f"{path}: the glTF has no animations (nothing to import as a clip)")
    targets = {ch.target.node for a in anims for ch in a.channels or []
               if ch.target and ch.target.node is not None and ch.target.path in ("rotation", "translation")}
    gs = gltf_skeleton(gltf, str(path), targets, profile)
    out = []
    for k, anim in enumerate(anims):
        name = path.stem if len(anims) == 1 else (anim.name or f"{path.stem}-{k + 1}")
        where = f"{path}, animation {anim.name or k}"
        out.append(GltfClip(name, path, *_motion(gltf, anim, gs, fps, where)))
    return out


def _motion(gltf: gl.GLTF2, anim: gl.Animation, gs: GltfSkeleton, fps: float,
            where: str) -> tuple[Motion, tuple[str, ...]]:
    sk = gs.skeleton
    joint_of = gs.joint_of_node()
    channels = []
    for ch in anim.channels or []:
        if ch.target is None or ch.target.node is None or ch.target.path not in ("rotation", "translation"):
            continue  # weights, scale, pointer extensions: not part of a skeleton's motion
        sampler = anim.samplers[ch.sampler]
        times = read_accessor(gltf, sampler.input, where)[:, 0]
        if len(times) and np.any(np.diff(times) < 0):
            raise GltfError(f"{where}: key times of a channel are not increasing")
        values = read_accessor(gltf, sampler.output, where)
        channels.append((joint_of.get(ch.target.node), ch.target.path, times, values,
                         sampler.interpolation or "LINEAR"))
    channels = [c for c in channels if c[0] is not None and len(c[2])]
    if not channels:
        raise GltfError(f"{where}: the animation moves no joint (no rotation or translation channels)")
    t0 = min(c[2][0] for c in channels)
    t1 = max(c[2][-1] for c in channels)
    T = max(1, int(round((t1 - t0) * fps)) + 1)
    at = t0 + np.arange(T) / fps
    rotations = sk.rest_pose(T)
    translations: dict[int, np.ndarray] = {}
    for j, path, times, values, mode in channels:
        v = _sample(times, values, mode, at, path == "rotation")
        if path == "rotation":
            rotations[:, j] = v / np.linalg.norm(v, axis=1, keepdims=True)
        else:
            translations[j] = v * gs.parent_scale[j]  # node units -> metres, in the parent's frame
    warnings: list[str] = []
    root = np.broadcast_to(sk.offsets[0], (T, 3)).copy()
    mover = _moving_root(sk, translations)
    if mover is not None:
        # the mover's displacement (in its parent's frame) carried to the root, in world axes
        pw, _ = sk.fk(rotations, root)
        par = sk.parents[mover]
        delta = translations[mover] - sk.offsets[mover]
        root = root + (quat_rotate(pw[:, par], delta) if mover else translations[0] - sk.offsets[0])
    for j in sorted(set(translations) - {mover}):
        moved = np.abs(translations[j] - sk.offsets[j]).max()
        if moved > 1e-4:
            warnings.append(f"{where}: joint {sk.names[j]!r} is translated by up to {moved * 1000:.1f} mm; "
                            "only the root's (or the hips') translation is kept")
    motion = Motion(skeleton=sk, fps=float(fps), rotations=rotations, root_translation=root,
                    face=np.zeros((T, len(ARKIT_BLENDSHAPES))))
    return motion, tuple(warnings)


def _moving_root(sk, translations: dict[int, np.ndarray]) -> int | None:
    """The joint whose translation drives the whole body: the root, else the highest translated joint
    on the way from the root to the hips (ancestors above the hips rarely move)."""
    if 0 in translations:
        return 0
    chain = []
    if sk.has_role("hips"):
        j = sk.role_index("hips")
        while j > 0:
            chain.append(j)
            j = int(sk.parents[j])
    for j in reversed(chain):
        if j in translations:
            return j
    return None
