"""Build the demo dictionary (assets/dictionary/demo/) from the sign descriptions in this package."""

from __future__ import annotations

from pathlib import Path

from ...skeleton import Skeleton
from ..load import DEMO_DICTIONARY
from ..store import ClipRecord, write_dictionary
from .checks import clip_problems
from .compile import FPS, Rig, compile_sign
from .handshapes import SW_REF
from .signs import all_signs

AVATAR_SKELETON: Path = Path(__file__).resolve().parents[3] / "assets" / "avatar" / "skeleton.json"

META = {
    "name": "demo-dgs",
    "description": (
        "Demo German Sign Language (DGS) dictionary covering every gloss the upstream MMS examples name: "
        "rest pose, INDEX, NICHT, ZUG, KOELN, KOMMEN(-von-hinten), the finger alphabet, numbers, ordinals."
    ),
    "licence": "Apache-2.0 (authored for this project)",
    "synthetic": True,
    "notes": (
        "SYNTHETIC: authored from readable descriptions (converter/dictionary/demo/), solved by IK onto "
        "the default avatar; NOT motion capture and NOT validated by signers. Do not use it to learn or "
        f"judge DGS. Handshape reference: {SW_REF}. Rest pose: arms hanging relaxed beside the thighs."
    ),
    "source": "converter/dictionary/demo (mms-player dictionary build-demo)",
}


def _handshapes(sign) -> dict[str, list[str]]:
    """Handshape names per hand in key order (repeats folded), for the index."""
    out: dict[str, list[str]] = {}
    for role in ("dom", "ndom"):
        names: list[str] = []
        for k in sign.keys:
            hand = getattr(k, role)
            if hand is not None and (not names or names[-1] != hand.shape):
                names.append(hand.shape)
        if names:
            out[role] = names
    return out


def build_clips(skeleton: Skeleton) -> list[ClipRecord]:
    """Every demo sign compiled on `skeleton`; ValueError naming the signs that fail the checks."""
    rig = Rig(skeleton)
    signs = all_signs()
    rest = compile_sign(next(s for s in signs if s.gloss.cls == "gest"), rig, FPS)
    out, problems = [], []
    for sign in signs:
        motion = compile_sign(sign, rig, FPS)
        problems += [f"{sign.gloss}: {p}" for p in clip_problems(motion, rest)]
        keyed = [k.t for k in sign.keys] + [k.t + k.hold for k in sign.keys]
        stroke = [round(min(keyed), 4), round(max(keyed), 4)] if keyed else [0.0, 0.0]
        out.append(ClipRecord(
            gloss=sign.gloss, motion=motion, source=sign.source, licence=META["licence"],
            description=sign.description,
            extra={"stroke": stroke, "handshapes": _handshapes(sign), **dict(sign.extra)},
        ))
    if problems:
        raise ValueError("demo signs fail the clip checks:\n  " + "\n  ".join(problems))
    return out


def build_demo(out: str | Path | None = None, skeleton_path: str | Path | None = None) -> Path:
    """Compile every demo sign and write the dictionary folder; returns the folder."""
    folder = Path(out) if out is not None else DEMO_DICTIONARY
    skeleton = Skeleton.load(skeleton_path or AVATAR_SKELETON)
    write_dictionary(folder, skeleton, build_clips(skeleton), META)
    return folder
