"""The engine as the server uses it: the dictionary and avatar loaded once, MMS bytes in, JSON/bytes out.

Every entry point takes the MMS as bytes (never a path) and raises ApiError with the engine's
diagnostics (row, column, message) for bad input.
"""

from __future__ import annotations

from pathlib import Path

from converter import pipeline
from converter.avatar import avatar_path, load_avatar_skeleton
from converter.dictionary import load_dictionary
from converter.gloss import GlossRef
from converter.gltf import glb
from converter.hamnosys.fields import notation_fields
from converter.limits import LimitExceeded
from converter.pipeline import PlanOptions, PlanResult, RealizeOptions, RealizeResult
from converter.realize import check_output_size
from converter.realize.pieces import PieceCache
from converter.realize.rowcache import RowCache
from converter.timeline.plan import Plan
from converter.writers import write_upstream_json
from converter.writers.glb import build_document
from converter.writers.handpaths import KEY as HAND_PATHS
from converter.writers.handpaths import add_hand_paths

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


def _dicts(diagnostics) -> list[dict]:
    return [d.to_dict() if hasattr(d, "to_dict") else dict(d) for d in diagnostics]


class Engine:
    def __init__(self, config: ServerConfig) -> None:
        self.config = config
        self.dictionary = load_dictionary(config.dictionary)
        self.avatar_path: Path = avatar_path()
        self.avatar_skeleton = load_avatar_skeleton()
        self.rig = pipeline.dictionary_rig(self.dictionary)
        self._dictionary_json = self._build_dictionary_json()  # the dictionary never changes
        # Rows realised before, kept for the next edit (each compute worker has its own copy: the
        # editor's edits reach the same worker while it is free, converter/realize/rowcache.py).
        self.row_cache = RowCache(config.row_cache_bytes)
        # ... and the pieces of the transitions and guards (converter/realize/pieces.py)
        self.pieces = PieceCache(config.row_cache_bytes)

    # -- planning ---------------------------------------------------------------------------------
    def plan(self, data: bytes, options: PlanOptions) -> PlanResult:
        """-> PlanResult with a plan; ApiError(400) with the diagnostics when the MMS has errors."""
        result = pipeline.check(bytes(data), self.dictionary, options)
        if result.errors or result.plan is None:
            raise ApiError(400, _dicts(result.errors) or [problem("the MMS could not be planned",
                                                                  code="no-plan")],
                           _dicts(result.warnings))
        self._check_limits(result.plan)
        return result

    def check_json(self, data: bytes, options: PlanOptions) -> tuple[int, dict]:
        """The `mms-player check --json` answer: (200, plan) or (400, the same shape with errors)."""
        result = pipeline.check(bytes(data), self.dictionary, options)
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
    def check_output(self, plan: Plan, fps: float) -> None:
        """LimitExceeded before realising when the motion would exceed max_output_values (frames x joints).

        The frame count is the engine's own (converter.realize.output_frames); the error names the
        server's setting, which is what an operator can change."""
        joints = self.dictionary.skeleton.joint_count
        limit = self.config.max_output_values
        try:
            check_output_size(plan, fps, joints, limit)
        except LimitExceeded as exc:
            raise LimitExceeded("max_output_values", limit, exc.actual,
                                f"the animation would have {exc.actual:,} frame x joint values, more than "
                                f"the {limit:,} this server makes per request",
                                hint="lower fps, or a shorter MMS") from None

    def realize_plan(self, plan: Plan, options: RealizeOptions) -> RealizeResult:
        self.check_output(plan, options.fps)
        try:
            return pipeline.realise(plan, self.dictionary, options,
                                    max_frames=self.config.max_duration * self.config.max_fps,
                                    cache=self.row_cache, pieces=self.pieces)
        except LimitExceeded as exc:
            raise ApiError.one(413, exc.message, code="too-many-frames", value=f"{exc.actual:.0f}",
                               field="fps", hint=exc.hint) from None

    def plan_and_realize(self, data: bytes, plan: PlanOptions,
                         settings: RealizeOptions) -> tuple[PlanResult, RealizeResult]:
        """The MMS planned, then realised: (the plan with its warnings, the realisation)."""
        planned = self.plan(data, plan)
        return planned, self.realize_plan(planned.plan, settings)

    def write(self, result: RealizeResult, fmt: str, embed_avatar: bool = False,
              avatar: AvatarRig | None = None) -> bytes:
        """The animation as bytes in `fmt` (glb, gltf, bvh, json = upstream JSON). `avatar`: a user's
        avatar (glb/gltf only): the animation retargeted onto its skeleton, channels on its nodes."""
        if avatar is not None and fmt in ("glb", "gltf"):
            return pipeline.write(result, fmt, self.dictionary, avatar_skeleton=avatar.skeleton)
        return pipeline.write(result, fmt, self.dictionary, avatar_skeleton=self.avatar_skeleton,
                              embed_avatar=self.avatar_path if embed_avatar else None)

    def edit_glb(self, result: RealizeResult, warnings: list, with_paths: bool,
                 avatar: AvatarRig | None = None) -> bytes:
        """The animation GLB (as write(..., "glb")) with what the editor needs besides the motion in
        the document's own extras: the warnings, and with `with_paths` the hand paths (binary,
        converter/writers/handpaths.py)."""
        doc = build_document(result.motion, avatar.skeleton if avatar is not None else self.avatar_skeleton)
        extras: dict = {"warnings": warnings}
        if with_paths:
            extras[HAND_PATHS] = add_hand_paths(doc, result.hand_paths, result.motion.fps)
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
        return pipeline.sign_plan(self.dictionary, gloss)
