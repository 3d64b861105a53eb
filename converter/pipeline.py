"""The one sequence from an MMS to an animation file: read -> plan -> realise -> write.

`mms-player check` / `realize` (mms_player/cli) and the server (server/engine.py) both go through
these functions, so the steps, their order and the writers' per-format options have one owner.
Bad input comes back as diagnostics (read, plan) or as ValueError / LimitExceeded (realise), never
as a partial file.
"""

from __future__ import annotations

import os
from pathlib import Path

from .dictionary.base import Dictionary
from .gloss import GlossRef, Lexicon
from .limits import MAX_FPS, LimitExceeded
from .mms.reader import read_mms
from .realize import RealizeOptions, RealizeResult, realize
from .realize.pieces import PieceCache
from .realize.rowcache import RowCache
from .skeleton import Skeleton
from .timeline.plan import Plan, PlannedRow
from .timeline.planner import PlanOptions, PlanResult, plan_mms
from .writers import write_motion

__all__ = ["MAX_FPS", "LimitExceeded", "PlanOptions", "PlanResult", "RealizeOptions", "RealizeResult",
           "check", "realise", "sign_plan", "write"]


def check(source: str | bytes | os.PathLike, lexicon: Lexicon | None = None,
          options: PlanOptions | None = None) -> PlanResult:
    """Read + plan. Errors and warnings come back in the result, never as exceptions."""
    options = options or PlanOptions()
    table = read_mms(source, inflections=not options.without_inflection)
    return plan_mms(table, lexicon, options)


def sign_plan(dictionary: Dictionary, gloss: GlossRef) -> Plan:
    """One known sign alone at its recorded length (previews); KeyError for an unknown gloss."""
    entry = dictionary.entry(gloss)
    if entry is None:
        raise KeyError(str(gloss))
    row = PlannedRow(row=1, gloss=gloss, text=str(gloss), start=0.0, end=entry.duration, speed=1.0)
    return Plan(rows=(row,), duration=entry.duration, fps=entry.fps, mode="relative")


def check_frames(plan: Plan, fps: float, max_frames: float) -> None:
    """LimitExceeded when the plan sampled at `fps` would have more than `max_frames` frames."""
    frames = plan.duration * fps
    if frames > max_frames:
        raise LimitExceeded("frames", max_frames, frames, "the animation would have too many frames",
                            hint="lower fps")


def realise(plan: Plan, dictionary: Dictionary, options: RealizeOptions | None = None,
            max_frames: float | None = None, cache: RowCache | None = None,
            pieces: PieceCache | None = None) -> RealizeResult:
    """The plan as motion on the dictionary's skeleton; `max_frames` is checked before any array.
    `cache`: per-row work kept between calls (converter/realize/rowcache.py), `pieces`: the
    transitions' and guards' (converter/realize/pieces.py); the caller owns them."""
    options = options or RealizeOptions()
    if not (0 < options.fps <= MAX_FPS):
        raise ValueError(f"fps {options.fps:g}: give a frame rate between 1 and {MAX_FPS:g}")
    if max_frames is not None:
        check_frames(plan, options.fps, max_frames)
    return realize(plan, dictionary, options, cache, pieces)


def write(result: RealizeResult, fmt: str, dictionary: Dictionary, *,
          avatar_skeleton: Skeleton | None = None, embed_avatar: Path | str | None = None) -> bytes:
    """The animation as bytes in `fmt`: glb / gltf (on `avatar_skeleton`, default the built-in avatar;
    `embed_avatar`: the avatar GLB to include), bvh (a BVH dictionary's own rig: names, axes, units),
    json (upstream's animation JSON, in the dictionary's rig)."""
    opts: dict[str, object] = {}
    if fmt in ("glb", "gltf"):
        opts = {"avatar_skeleton": avatar_skeleton, "embed_avatar": embed_avatar}
    elif fmt == "json":
        opts = {"rig": dictionary_rig(dictionary)}
    elif fmt == "bvh":
        opts = {"avatar_skeleton": avatar_skeleton, "bvh_format": dictionary.meta.get("bvh_format")}
    return write_motion(result.motion, fmt, **opts)


def dictionary_rig(dictionary: Dictionary):  # -> converter.rigs.Rig
    """The rig whose bone axes upstream's JSON is written in: the dictionary's own, else upstream's."""
    from .rigs import rig_for  # lazy: the rig profiles are read only for JSON and Blender output

    return rig_for(dictionary.skeleton, dictionary.meta.get("rig"))
