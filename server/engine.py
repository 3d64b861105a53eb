"""The engine as the server uses it: the dictionary and avatar loaded once, MMS bytes in, JSON/bytes out.

Every entry point takes the MMS as bytes (never a path) and raises ApiError with the engine's
diagnostics (row, column, message) for bad input.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from converter.avatar import avatar_path, load_avatar_skeleton
from converter.dictionary import load_dictionary
from converter.gloss import GlossRef
from converter.gltf import glb
from converter.hamnosys.fields import notation_fields
from converter.mms import check
from converter.realize import RealizeOptions, RealizeResult, realize
from converter.rigs import rig_for
from converter.timeline.plan import Plan, PlannedRow
from converter.timeline.planner import PlanOptions, PlanResult
from converter.writers import write_motion, write_upstream_json
from converter.writers.glb import build_document

from .avatar_rig import AvatarRig
from .config import ServerConfig
from .errors import ApiError, problem
from .inputs import too_many_rows

FORMATS = ("glb", "gltf", "bvh", "json", "paths")
MIME = {
    "glb": "model/gltf-binary",
    "gltf": "model/gltf+json",
    "bvh": "application/octet-stream",
    "json": "application/json",
    "paths": "application/json",
}


@dataclass(frozen=True)
class PlanSettings:
    mode: str = "auto"
    without_inflection: bool = False
    ignore_gloss_duration: bool = False

    def options(self) -> PlanOptions:
        return PlanOptions(mode=self.mode, ignore_gloss_duration=self.ignore_gloss_duration,
                           without_inflection=self.without_inflection)


@dataclass(frozen=True)
class RealizeSettings:
    fps: float = 60.0
    mirror: bool = False


def _dicts(diagnostics) -> list[dict]:
    return [d.to_dict() if hasattr(d, "to_dict") else dict(d) for d in diagnostics]


class Engine:
    def __init__(self, config: ServerConfig) -> None:
        self.config = config
        self.dictionary = load_dictionary(config.dictionary)
        self.avatar_path: Path = avatar_path()
        self.avatar_skeleton = load_avatar_skeleton()
        # The rig whose bone axes upstream's JSON is written in: the dictionary's own, else upstream's.
        self.rig = rig_for(self.dictionary.skeleton, self.dictionary.meta.get("rig"))
        self._dictionary_json = self._build_dictionary_json()  # the dictionary never changes

    # -- planning ---------------------------------------------------------------------------------
    def plan(self, data: bytes, settings: PlanSettings) -> PlanResult:
        """-> PlanResult with a plan; ApiError(400) with the diagnostics when the MMS has errors."""
        result = check(bytes(data), self.dictionary, settings.options())
        if result.errors or result.plan is None:
            raise ApiError(400, _dicts(result.errors) or [problem("the MMS could not be planned",
                                                                  code="no-plan")],
                           _dicts(result.warnings))
        self._check_limits(result.plan)
        return result

    def check_json(self, data: bytes, settings: PlanSettings) -> tuple[int, dict]:
        """The `mms-player check --json` answer: (200, plan) or (400, the same shape with errors)."""
        result = check(bytes(data), self.dictionary, settings.options())
        if result.ok:
            self._check_limits(result.plan)
        return (200 if result.ok else 400), result.to_dict()

    def _check_limits(self, plan: Plan) -> None:
        rows = len({r.row for r in plan.rows})
        if rows > self.config.max_rows:
            raise too_many_rows(rows, self.config.max_rows)
        if plan.duration > self.config.max_duration:
            raise ApiError.one(413, f"the MMS lasts {plan.duration:.1f} s, more than the "
                                    f"{self.config.max_duration:g} s this server realises",
                               code="too-long", value=f"{plan.duration:.3f}",
                               hint="split it, or shorten durations and transitions")

    # -- realisation ------------------------------------------------------------------------------
    def realize_plan(self, plan: Plan, settings: RealizeSettings) -> RealizeResult:
        frames = plan.duration * settings.fps
        if frames > self.config.max_duration * self.config.max_fps:
            raise ApiError.one(413, "the animation would have too many frames", code="too-many-frames",
                               value=f"{frames:.0f}", field="fps", hint="lower fps")
        return realize(plan, self.dictionary, RealizeOptions(fps=settings.fps, mirror=settings.mirror))

    def plan_and_realize(self, data: bytes, plan: PlanSettings,
                         settings: RealizeSettings) -> tuple[PlanResult, RealizeResult]:
        """The MMS planned, then realised: (the plan with its warnings, the realisation)."""
        planned = self.plan(data, plan)
        return planned, self.realize_plan(planned.plan, settings)

    def write(self, result: RealizeResult, fmt: str, embed_avatar: bool = False,
              avatar: AvatarRig | None = None) -> bytes:
        """The animation as bytes in `fmt` (glb, gltf, bvh, json = upstream JSON). `avatar`: a user's
        avatar (glb/gltf only): the animation retargeted onto its skeleton, channels on its nodes."""
        opts: dict[str, object] = {}
        if fmt in ("glb", "gltf") and avatar is not None:
            opts = {"avatar_skeleton": avatar.skeleton}
        elif fmt in ("glb", "gltf"):
            opts = {"avatar_skeleton": self.avatar_skeleton,
                    "embed_avatar": self.avatar_path if embed_avatar else None}
        elif fmt == "json":
            opts = {"rig": self.rig}
        elif fmt == "bvh":  # a BVH dictionary's own rig (names, axes, units), as `mms-player realize`
            opts = {"avatar_skeleton": self.avatar_skeleton,
                    "bvh_format": self.dictionary.meta.get("bvh_format")}
        return write_motion(result.motion, fmt, **opts)

    def edit_glb(self, result: RealizeResult, extras: dict, avatar: AvatarRig | None = None) -> bytes:
        """The animation GLB (as write(..., "glb")) with `extras` as the document's own extras: what
        the editor needs besides the motion (diagnostics, hand paths) in the same file."""
        doc = build_document(result.motion, avatar.skeleton if avatar is not None else self.avatar_skeleton)
        doc.json["extras"] = extras
        return glb(doc)

    def upstream_json(self, result: RealizeResult) -> dict:
        return write_upstream_json(result.motion, self.rig)

    # -- the dictionary ---------------------------------------------------------------------------
    def dictionary_json(self) -> dict:
        """GET /api/dictionary's answer, built once at start-up."""
        return self._dictionary_json

    def _build_dictionary_json(self) -> dict:
        entries = self.dictionary.entries()
        return {
            "name": self.dictionary.name,
            "count": len(entries),
            "recorded": sum(e.recorded for e in entries),
            "layers": list(self.dictionary.meta.get("layers", [self.dictionary.name])),
            "glosses": [{"gloss": str(e.gloss), "class": e.gloss.cls, "name": e.gloss.name,
                         "duration": round(e.duration, 6), "frames": e.frames, "fps": e.fps,
                         **e.provenance(), **notation_fields(e.extra)} for e in entries],
        }

    def lookup(self, text: str) -> GlossRef:
        """A known gloss, or 404 with the nearest known ones. Lookup goes through the index only."""
        gloss = GlossRef.parse(text)
        if gloss in self.dictionary:
            return gloss
        near = [str(g) for g in self.dictionary.nearest(gloss)] if len(text) <= 200 else []
        hint = f"did you mean {', '.join(near)}?" if near else "GET /api/dictionary lists the glosses"
        raise ApiError.one(404, "no such gloss in the dictionary", code="unknown-gloss",
                           value=text[:200], hint=hint)

    def sign_plan(self, gloss: GlossRef) -> Plan:
        """One sign alone at its recorded length (for previews)."""
        entry = self.dictionary.entry(gloss)
        duration = entry.duration
        row = PlannedRow(row=1, gloss=gloss, text=str(gloss), start=0.0, end=duration, speed=1.0)
        return Plan(rows=(row,), duration=duration, fps=entry.fps, mode="relative")
