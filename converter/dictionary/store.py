"""Our on-disk dictionary format: a folder with `index.json`, `skeleton.json` and one clip per gloss.

Layout (docs/dictionary.md):

    index.json      dictionary metadata + one entry per gloss (class, name, clip file, frames, fps, ...)
    skeleton.json   the skeleton the clips were made on (converter/skeleton.py format, with roles)
    clips/*.npz     one clip per gloss, canonical form:
                      roles      (R,) role names (VRM 1.0 humanoid bones) the clip animates
                      rotations  (T, R, 4) int16, unit quaternion xyzw * 32767, relative to the rest:
                                 local = rest_local * relative
                      hips       (T, 3) float32, the root's displacement from its rest position, metres
                      face       (T, 52) uint8, ARKit weights * 255 in converter.face order

Gloss text never becomes a path: every look-up goes through the index, and clip file names come from
`clip_filename` (a sanitised name plus a hash), checked again on reading.
"""

from __future__ import annotations

import hashlib
import io
import json
import re
import zipfile
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from ..face import ARKIT_BLENDSHAPES
from ..gloss import GlossRef
from ..motion import Motion
from ..skeleton import Skeleton
from .base import Dictionary, Entry, Source

FORMAT = "mms-player-dictionary"
VERSION = 1
INDEX_FILE = "index.json"
SKELETON_FILE = "skeleton.json"
RIG_FILE = "rig.json"
CLIP_DIR = "clips"
_QUAT_SCALE = 32767.0
_FACE_SCALE = 255.0
_CLIP_NAME = re.compile(r"^[A-Za-z0-9_-]{1,80}\.npz$")
_ZIP_DATE = (2020, 1, 1, 0, 0, 0)  # fixed, so a rebuild writes the same bytes


class DictionaryError(ValueError):
    """A dictionary folder or file that cannot be used; the message says which file and field."""


@dataclass(frozen=True)
class ClipRecord:
    """What the writer needs per gloss besides the motion itself."""

    gloss: GlossRef
    motion: Motion
    source: Source | str = ""
    licence: str = ""
    description: str = ""
    extra: Mapping[str, object] = field(default_factory=dict)
    recorded: bool | None = None  # None: as the dictionary's `synthetic` flag says


def clip_filename(gloss: GlossRef) -> str:
    """A file name for a gloss's clip: readable part sanitised, uniqueness from a hash of the gloss."""
    readable = re.sub(r"[^A-Za-z0-9]+", "_", f"{gloss.cls}-{gloss.name}").strip("_")[:40] or "gloss"
    digest = hashlib.sha256(str(gloss).encode("utf-8")).hexdigest()[:10]
    return f"{readable}-{digest}.npz"


# -- writing -------------------------------------------------------------------------------------------
def encode_clip(motion: Motion) -> dict[str, np.ndarray]:
    """Canonical arrays of a motion: rotations on roles relative to rest, root displacement, face."""
    sk = motion.skeleton
    roles = list(sk.roles)
    idx = np.array([sk.role_index(r) for r in roles], dtype=np.int64)
    T, R = motion.frames, len(roles)
    rest = Rotation.from_quat(np.tile(sk.rest_rotations[idx], (T, 1)))
    local = Rotation.from_quat(motion.rotations[:, idx].reshape(-1, 4))
    rel = (rest.inv() * local).as_quat().reshape(T, R, 4)
    rel *= np.where(rel[..., 3:4] < 0, -1.0, 1.0)  # one hemisphere: w >= 0, smaller files
    moving = np.any(np.abs(rel[..., :3]) > 0.5 / _QUAT_SCALE, axis=(0, 2))
    keep = np.flatnonzero(moving)
    return {
        "roles": np.array([roles[k] for k in keep], dtype="U32"),
        "rotations": np.round(rel[:, keep] * _QUAT_SCALE).astype(np.int16),
        "hips": (motion.root_translation - sk.offsets[0]).astype(np.float32),
        "face": np.round(np.clip(motion.face, 0.0, 1.0) * _FACE_SCALE).astype(np.uint8),
    }


def _write_npz(path: Path, arrays: Mapping[str, np.ndarray]) -> None:
    """Like np.savez_compressed, but with fixed zip timestamps so the bytes are reproducible."""
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for key, arr in arrays.items():
            buf = io.BytesIO()
            np.lib.format.write_array(buf, np.ascontiguousarray(arr), allow_pickle=False)
            info = zipfile.ZipInfo(f"{key}.npy", date_time=_ZIP_DATE)
            info.compress_type = zipfile.ZIP_DEFLATED
            zf.writestr(info, buf.getvalue(), compresslevel=9)


def write_dictionary(
    folder: str | Path,
    skeleton: Skeleton,
    clips: Iterable[ClipRecord],
    meta: Mapping[str, object],
) -> Path:
    """Write a dictionary folder (index.json, skeleton.json, clips/). Returns the index path.

    `meta` holds the dictionary-level fields (name, licence, synthetic, notes, description, source).
    The folder must be new, empty or an existing dictionary (never another folder's files); old clip
    files in clips/ are removed so the folder holds exactly what the index names. Records that share
    one Motion object (glosses that are aliases of one sign) share one clip file.
    """
    root = Path(folder)
    if root.exists() and (not root.is_dir() or (any(root.iterdir()) and not (root / INDEX_FILE).is_file())):
        raise DictionaryError(f"{root}: exists and is not a dictionary folder; write to a new or empty one")
    clip_dir = root / CLIP_DIR
    clip_dir.mkdir(parents=True, exist_ok=True)
    for old in clip_dir.glob("*.npz"):
        old.unlink()
    skeleton.save(root / SKELETON_FILE)
    rig_path = root / RIG_FILE  # the bones' own rest axes (converter/rigs/rig.py), when known
    if isinstance(meta.get("rig"), Mapping):
        rig_path.write_text(json.dumps(meta["rig"], indent=1) + "\n", encoding="utf-8")
    elif rig_path.exists():
        rig_path.unlink()
    entries = []
    fps_seen = set()
    synthetic = bool(meta.get("synthetic", False))
    written: dict[int, str] = {}  # id(motion) -> its clip file
    for rec in sorted(clips, key=lambda c: (c.gloss.cls, c.gloss.name)):
        m = rec.motion
        if m.skeleton is not skeleton and m.skeleton.names != skeleton.names:
            raise DictionaryError(f"clip {rec.gloss}: made on another skeleton than the dictionary's")
        if id(m) in written:  # several glosses of one clip (aliases): one file
            name = written[id(m)]
        else:
            name = written[id(m)] = clip_filename(rec.gloss)
            _write_npz(clip_dir / name, encode_clip(m))
        fps_seen.add(float(m.fps))
        entries.append(
            {
                "gloss": str(rec.gloss),
                "class": rec.gloss.cls,
                "id": rec.gloss.name,
                "clip": f"{CLIP_DIR}/{name}",
                "frames": m.frames,
                "fps": float(m.fps),
                "duration": round(m.duration, 6),
                "source": _source_json(rec.source),
                "licence": rec.licence,
                "recorded": (not synthetic) if rec.recorded is None else bool(rec.recorded),
                "description": rec.description,
                **({"extra": dict(rec.extra)} if rec.extra else {}),
            }
        )
    index = {
        "format": FORMAT,
        "version": VERSION,
        "name": str(meta.get("name", root.name)),
        "description": str(meta.get("description", "")),
        "licence": str(meta.get("licence", "")),
        "synthetic": synthetic,
        "notes": str(meta.get("notes", "")),
        "source": str(meta.get("source", "")),
        "fps": fps_seen.pop() if len(fps_seen) == 1 else None,
        "skeleton": SKELETON_FILE,
        "clip_encoding": {
            "rotations": "int16 xyzw * 32767, relative to rest (local = rest * relative), per role",
            "hips": "float32 metres, root displacement from its rest position",
            "face": "uint8 ARKit weights * 255",
        },
        "entries": entries,
    }
    path = root / INDEX_FILE
    path.write_text(json.dumps(index, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
    return path


def _source_json(source: Source | str) -> object:
    """A plain description stays a string (as older indexes have it); file/package/version an object."""
    src = Source.of(source)
    if not (src.file or src.package or src.version):
        return src.text
    return {"file": src.file, "package": src.package, "version": src.version,
            **({"text": src.text} if src.text else {})}


# -- reading -------------------------------------------------------------------------------------------
def _read_json(path: Path) -> object:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise DictionaryError(f"{path}: file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise DictionaryError(f"{path}: cannot read: {exc}") from None
    except json.JSONDecodeError as exc:
        raise DictionaryError(f"{path}: not valid JSON (line {exc.lineno}, column {exc.colno})") from None


def _entry_from_json(item: object, k: int, root: Path, index_path: Path, synthetic: bool) -> Entry:
    where = f"{index_path}: entries[{k}]"
    if not isinstance(item, dict):
        raise DictionaryError(f"{where}: expected an object")
    cls, name = item.get("class"), item.get("id")
    if not isinstance(cls, str) or not isinstance(name, str) or not cls.strip() or not name.strip():
        raise DictionaryError(f"{where}: 'class' and 'id' must be non-empty strings")
    # An MMS cell is read trimmed, so a gloss is known by its trimmed name (else no MMS could name it).
    cls, name = cls.strip(), name.strip()
    clip = item.get("clip")
    if not isinstance(clip, str):
        raise DictionaryError(f"{where} ({cls}:{name}): 'clip' must be a file name")
    head, _, fname = clip.rpartition("/")
    if head != CLIP_DIR or not _CLIP_NAME.match(fname):
        raise DictionaryError(f"{where} ({cls}:{name}): clip {clip!r} is not a file in {CLIP_DIR}/")
    try:
        frames, fps = int(item["frames"]), float(item["fps"])
    except (KeyError, TypeError, ValueError):
        raise DictionaryError(f"{where} ({cls}:{name}): 'frames' and 'fps' must be numbers") from None
    if frames < 1 or not fps > 0:
        raise DictionaryError(f"{where} ({cls}:{name}): needs frames >= 1 and fps > 0")
    extra = {
        "clip_path": str(root / CLIP_DIR / fname),
        "description": str(item.get("description", "")),
        **dict(item.get("extra") or {}),
    }
    source = item.get("source", "")
    if not isinstance(source, str | dict):
        raise DictionaryError(f"{where} ({cls}:{name}): 'source' must be text or an object "
                              "with file, package, version")
    recorded = item.get("recorded", not synthetic)  # older indexes: the dictionary-level flag
    if not isinstance(recorded, bool):
        raise DictionaryError(f"{where} ({cls}:{name}): 'recorded' must be true or false")
    return Entry(
        gloss=GlossRef(cls, name),
        frames=frames,
        fps=fps,
        source=Source.of(source),
        licence=str(item.get("licence", "")),
        extra=extra,
        recorded=recorded,
    )


def decode_clip(arrays: Mapping[str, np.ndarray], skeleton: Skeleton, fps: float, where: str) -> Motion:
    """Motion on `skeleton` from a clip's canonical arrays; roles the skeleton lacks are dropped."""
    try:
        roles = [str(r) for r in arrays["roles"]]
        rel_q = np.asarray(arrays["rotations"], dtype=np.float64) / _QUAT_SCALE
        hips = np.asarray(arrays["hips"], dtype=np.float64)
        face = np.asarray(arrays["face"], dtype=np.float64) / _FACE_SCALE
    except KeyError as exc:
        raise DictionaryError(f"{where}: missing array {exc}") from None
    T = hips.shape[0] if hips.ndim == 2 else -1
    if T < 1 or hips.shape != (T, 3) or rel_q.shape != (T, len(roles), 4) or face.shape != (T, 52):
        raise DictionaryError(f"{where}: arrays have inconsistent shapes")
    norms = np.linalg.norm(rel_q, axis=-1, keepdims=True)
    if not np.all(np.isfinite(rel_q)) or np.any(norms < 0.5) or not np.all(np.isfinite(hips)):
        raise DictionaryError(f"{where}: rotations or hips hold invalid numbers")
    rot = skeleton.rest_pose(T)
    known = [(k, skeleton.role_index(r)) for k, r in enumerate(roles) if skeleton.has_role(r)]
    if known:
        src, dst = (np.array(v) for v in zip(*known, strict=True))
        rel = rel_q[:, src] / norms[:, src]
        if np.allclose(skeleton.rest_rotations[dst], [0.0, 0.0, 0.0, 1.0]):
            rot[:, dst] = rel  # world-aligned identity rests (the convention): nothing to compose
        else:
            rest = Rotation.from_quat(np.tile(skeleton.rest_rotations[dst], (T, 1)))
            rot[:, dst] = (rest * Rotation.from_quat(rel.reshape(-1, 4))).as_quat().reshape(T, len(dst), 4)
    assert face.shape[1] == len(ARKIT_BLENDSHAPES)
    return Motion(
        skeleton=skeleton,
        fps=fps,
        rotations=rot,
        root_translation=skeleton.offsets[0] + hips,
        face=face,
    )


def _load_clip(entry: Entry, skeleton: Skeleton) -> Motion:
    path = Path(str(entry.extra["clip_path"]))
    where = f"{path} ({entry.gloss})"
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: data[k] for k in data.files}
    except FileNotFoundError:
        raise DictionaryError(f"{where}: clip file not found") from None
    except (OSError, ValueError, zipfile.BadZipFile) as exc:
        raise DictionaryError(f"{where}: not a readable clip: {exc}") from None
    motion = decode_clip(arrays, skeleton, entry.fps, where)
    if motion.frames != entry.frames:
        raise DictionaryError(f"{where}: has {motion.frames} frames, the index says {entry.frames}")
    return motion


def read_dictionary(folder: str | Path) -> Dictionary:
    """Read a dictionary folder in our format; clips load lazily, on first `clip(gloss)`."""
    root = Path(folder)
    index_path = root / INDEX_FILE
    index = _read_json(index_path)
    if not isinstance(index, dict) or index.get("format") != FORMAT:
        raise DictionaryError(f"{index_path}: not an {FORMAT} index ('format' must be {FORMAT!r})")
    if index.get("version") != VERSION:
        raise DictionaryError(f"{index_path}: unsupported version {index.get('version')!r}")
    items = index.get("entries")
    if not isinstance(items, list):
        raise DictionaryError(f"{index_path}: 'entries' must be a list")
    skel_path = root / SKELETON_FILE
    skel_data = _read_json(skel_path)
    try:
        skeleton = Skeleton.from_dict(skel_data)  # type: ignore[arg-type]
    except (KeyError, TypeError, ValueError) as exc:
        raise DictionaryError(f"{skel_path}: not a valid skeleton: {exc}") from None
    synthetic = bool(index.get("synthetic", False))
    entries = [_entry_from_json(item, k, root, index_path, synthetic) for k, item in enumerate(items)]
    seen: set[GlossRef] = set()
    for e in entries:
        if e.gloss in seen:
            raise DictionaryError(f"{index_path}: gloss {e.gloss} is listed twice")
        seen.add(e.gloss)
    meta = {k: v for k, v in index.items() if k != "entries"}
    if (root / RIG_FILE).is_file():
        meta["rig"] = _read_json(root / RIG_FILE)
    return Dictionary(
        skeleton,
        entries,
        lambda e: _load_clip(e, skeleton),
        name=str(index.get("name", root.name)),
        meta=meta,
    )
