"""glTF / GLB / VRM Animation (.vrma) files as sign clips, read with converter/gltf.

One clip per animation of a file (a file with one animation is one clip named after the file; with
several, each is named by its animation's name). Channels are sampled at a fixed rate (60 fps unless
asked) from the first key to the last: LINEAR rotations are slerped, STEP holds, CUBICSPLINE uses the
Hermite curve. Rotations land on the joints of the file's skeleton (converter/importers/gltf_nodes.py);
a translation of the root joint, or of the joint below it that the file moves (a Mixamo or VRM hips),
becomes the motion's root translation; other translations and all scales are not kept (warned).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..face import ARKIT_BLENDSHAPES
from ..gltf import Document, accessor_values, read_gltf
from ..motion import Motion
from ..quat import quat_rotate, slerp
from ..rigs import RigProfile
from .gltf_nodes import GltfError, GltfSkeleton, gltf_skeleton

SUFFIXES = (".glb", ".gltf", ".vrma")


@dataclass(frozen=True, eq=False)
class GltfClip:
    name: str  # the animation's name (or the file's stem)
    source: Path
    motion: Motion
    warnings: tuple[str, ...] = ()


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
    doc = read_gltf(path)
    anims = doc.json.get("animations", [])
    if not anims:
        raise GltfError(f"{path}: the glTF has no animations (nothing to import as a clip)")
    for k, anim in enumerate(anims):
        _check_animation(anim, f"{path}, animation {anim.get('name') or k}")
    moved = {t.get("node") for a in anims for t in _targets(a)
             if t.get("path") in ("rotation", "translation")}
    gs = gltf_skeleton(doc, str(path), {n for n in moved if isinstance(n, int)}, profile)
    out = []
    for k, anim in enumerate(anims):
        name = path.stem if len(anims) == 1 else (anim.get("name") or f"{path.stem}-{k + 1}")
        where = f"{path}, animation {anim.get('name') or k}"
        out.append(GltfClip(name, path, *_motion(doc, anim, gs, fps, where)))
    return out


def _targets(anim: dict) -> list[dict]:
    return [ch.get("target") or {} for ch in anim.get("channels") or []]


def _check_animation(anim: dict, where: str) -> None:
    for key in ("channels", "samplers"):
        items = anim.get(key) or []
        if not isinstance(items, list) or not all(isinstance(x, dict) for x in items):
            raise GltfError(f"{where}: its {key} are not a list of objects")
    if not all(isinstance(t, dict) for t in _targets(anim)):
        raise GltfError(f"{where}: a channel's target is not an object")


def _motion(doc: Document, anim: dict, gs: GltfSkeleton, fps: float,
            where: str) -> tuple[Motion, tuple[str, ...]]:
    sk = gs.skeleton
    joint_of = gs.joint_of_node()
    channels = []
    samplers = anim.get("samplers") or []
    for ch, target in zip(anim.get("channels") or [], _targets(anim), strict=True):
        if target.get("node") is None or target.get("path") not in ("rotation", "translation"):
            continue  # weights, scale, pointer extensions: not part of a skeleton's motion
        k = ch.get("sampler")
        if not isinstance(k, int) or not 0 <= k < len(samplers):
            raise GltfError(f"{where}: a channel names sampler {k!r}, which does not exist")
        sampler = samplers[k]
        times = accessor_values(doc, sampler.get("input"), where)[:, 0]
        if len(times) and np.any(np.diff(times) < 0):
            raise GltfError(f"{where}: key times of a channel are not increasing")
        values = accessor_values(doc, sampler.get("output"), where)
        channels.append((joint_of.get(target["node"]), target["path"], times, values,
                         sampler.get("interpolation") or "LINEAR"))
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
