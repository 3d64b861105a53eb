"""Build the demo dictionary (assets/dictionary/demo/) from the sign descriptions in this package."""

from __future__ import annotations

from pathlib import Path

from ...skeleton import Skeleton
from ..load import DEMO_DICTIONARY
from ..store import ClipRecord, write_dictionary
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


def build_clips(skeleton: Skeleton) -> list[ClipRecord]:
    rig = Rig(skeleton)
    out = []
    for sign in all_signs():
        motion = compile_sign(sign, rig, FPS)
        keyed = [k.t for k in sign.keys] + [k.t + k.hold for k in sign.keys]
        stroke = [round(min(keyed), 4), round(max(keyed), 4)] if keyed else [0.0, 0.0]
        out.append(ClipRecord(
            gloss=sign.gloss, motion=motion, source=sign.source, licence=META["licence"],
            description=sign.description, extra={"stroke": stroke, **dict(sign.extra)},
        ))
    return out


def build_demo(out: str | Path | None = None, skeleton_path: str | Path | None = None) -> Path:
    """Compile every demo sign and write the dictionary folder; returns the folder."""
    folder = Path(out) if out is not None else DEMO_DICTIONARY
    skeleton = Skeleton.load(skeleton_path or AVATAR_SKELETON)
    write_dictionary(folder, skeleton, build_clips(skeleton), META)
    return folder
