"""What runs in a compute worker (server/compute.py): functions of (engine, args...) -> a picklable answer.

Module-level functions, so a task travels to the worker by name; the worker's engine is the forked
copy of the server's (the dictionary already loaded). Large answers come back as bytes ready to send.
"""

from __future__ import annotations

import json

from converter.pipeline import PlanOptions, RealizeOptions, RealizeResult
from converter.realize.report import combined
from converter.writers.glb import annotation_dicts

from .avatar_rig import AvatarRig
from .engine import Engine
from .jsonable import jsonable


def check(engine: Engine, data: bytes, settings: PlanOptions) -> tuple[int, dict]:
    return engine.check_json(data, settings)


def paths_json(result: RealizeResult, **extra: object) -> bytes:
    """format=paths: the rows and each row's hand paths (before/after inflection), plus `extra`."""
    body = {"rows": jsonable(list(result.motion.annotations)), "hand_paths": jsonable(result.hand_paths),
            **extra}
    return json.dumps(body).encode("utf-8")


def realize(engine: Engine, data: bytes, psettings: PlanOptions, rsettings: RealizeOptions, fmt: str,
            embed: bool, avatar: AvatarRig | None) -> tuple[bytes, list]:
    """POST /api/realize: (the file in `fmt`, the warnings)."""
    planned, result = engine.plan_and_realize(data, psettings, rsettings)
    warnings = combined(jsonable(planned.warnings), jsonable(list(result.warnings)))
    if fmt == "paths":
        return paths_json(result, duration=planned.plan.duration, fps=result.motion.fps,
                          warnings=warnings), warnings
    return engine.write(result, fmt, embed_avatar=embed, avatar=avatar), warnings


def edit(engine: Engine, data: bytes, psettings: PlanOptions, rsettings: RealizeOptions, with_paths: bool,
         avatar: AvatarRig | None) -> tuple[bytes, list]:
    """POST /api/edit: (the animation GLB with the warnings, and the hand paths when asked, in its root
    extras; the warnings)."""
    planned, result = engine.plan_and_realize(data, psettings, rsettings)
    warnings = combined(jsonable(planned.warnings), jsonable(list(result.warnings)))
    return engine.edit_glb(result, warnings, with_paths, avatar=avatar), warnings


def upstream_animation(engine: Engine, data: bytes, psettings: PlanOptions,
                       rsettings: RealizeOptions) -> bytes:
    """POST /api/mms/animation: upstream's animation JSON, serialised here (it can be megabytes)."""
    body = engine.upstream_json(engine.plan_and_realize(data, psettings, rsettings)[1])
    return json.dumps(body, separators=(",", ":")).encode("utf-8") + b"\n"


def sign(engine: Engine, gloss, rsettings: RealizeOptions, fmt: str, avatar: AvatarRig | None) -> bytes:
    """GET/POST /api/dictionary/<gloss>: one sign alone."""
    result = engine.realize_plan(engine.sign_plan(gloss), rsettings)
    return paths_json(result) if fmt == "paths" else engine.write(result, fmt, avatar=avatar)


def export_animation(engine: Engine, data: bytes, plan: PlanOptions, fps: int,
                     mirror: bool) -> tuple[bytes, float, tuple]:
    """A video export's animation: (GLB, duration, rows), after the video's frame limit."""
    from .video.service import check_frames  # the video's own limit (frames of the film)

    planned = engine.plan(data, plan)
    check_frames(engine.config, fps, planned.plan.duration)
    result = engine.realize_plan(planned.plan, RealizeOptions(fps=float(fps), mirror=mirror))
    return (engine.write(result, "glb"), float(result.motion.duration),
            tuple(annotation_dicts(result.motion)))
