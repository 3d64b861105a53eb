"""The JSON/HTTP API under /api: check, realise, the upstream-compatible route, the dictionary."""

from __future__ import annotations

import functools
from pathlib import Path

from flask import Blueprint, Response, jsonify, request

from converter.limits import MAX_FPS
from converter.mms.columns import MODES
from converter.mms.schema import mms_schema
from converter.pipeline import PlanOptions, RealizeOptions

from . import tasks
from .answers import kept
from .avatar_rig import AvatarRig, avatar_of
from .compression import interactive
from .engine import FORMATS, MIME
from .inputs import Options, check_row_limit, mms_bytes, options_of
from .state import state

bp = Blueprint("api", __name__, url_prefix="/api")
OPENAPI = Path(__file__).with_name("openapi.json")


def plan_settings(opts: Options) -> PlanOptions:
    return PlanOptions(mode=opts.choice("mode", "auto", MODES),
                       without_inflection=opts.flag("without_inflection"),
                       ignore_gloss_duration=opts.flag("ignore_gloss_duration"))


def realize_settings(opts: Options) -> RealizeOptions:
    return RealizeOptions(fps=opts.number("fps", 60.0, 1.0, min(MAX_FPS, state().config.max_fps)),
                          mirror=opts.flag("mirror"))


def read_mms() -> bytes:
    data = mms_bytes(request)
    check_row_limit(data, state().config.max_rows)
    return data


def _attachment(body: bytes, fmt: str, name: str, warnings: list) -> Response:
    ext = "json" if fmt in ("json", "paths") else fmt
    resp = Response(body, mimetype=MIME[fmt])
    resp.headers["Content-Disposition"] = f'attachment; filename="{name}.{ext}"'
    resp.headers["X-MMS-Warnings"] = str(len(warnings))
    return resp


@bp.post("/check")
def check():
    opts = options_of(request)
    settings = plan_settings(opts)
    opts.raise_if_bad()
    data = read_mms()
    status, body = state().compute.run(tasks.check, data, settings)
    return jsonify(body), status


@bp.post("/realize")
def realize():
    opts = options_of(request)
    fmt = opts.choice("format", "glb", FORMATS)
    psettings, rsettings = plan_settings(opts), realize_settings(opts)
    embed = opts.flag("embed_avatar")
    opts.raise_if_bad()
    data = read_mms()
    avatar = avatar_of(request)  # a user's avatar: retarget onto it (server/avatar_rig.py)
    run = functools.partial(state().compute.run, tasks.realize, data, psettings, rsettings, fmt, embed,
                            avatar)
    # an identical request's answer is kept (server/answers.py); a user's avatar is not part of the key
    body, warnings = kept(run, data, psettings, rsettings, fmt, embed, keep=avatar is None)
    return _with_avatar(_attachment(body, fmt, "animation", warnings), avatar)


@bp.post("/edit")
def edit():
    """The editor's one request per edit: plan once, realise, and answer the animation GLB whose root
    `extras` carry the warnings (and, with `paths=1`, the hand paths); an MMS with errors gets 400
    {errors, warnings} like /api/check, so the editor marks the cells from the same answer."""
    opts = options_of(request)
    psettings, rsettings = plan_settings(opts), realize_settings(opts)
    with_paths = opts.flag("paths")
    opts.raise_if_bad()
    data = read_mms()
    avatar = avatar_of(request)
    body, warnings = state().compute.run(tasks.edit, data, psettings, rsettings, with_paths, avatar)
    return interactive(_with_avatar(_attachment(body, "glb", "animation", warnings), avatar))


def _with_avatar(resp: Response, avatar: AvatarRig | None) -> Response:
    if avatar is not None:
        resp.headers["X-MMS-Avatar"] = avatar.header()
    return resp


@bp.post("/mms/animation")
def upstream_animation():
    """Upstream's REST route: multipart `file` (or the body) -> upstream's animation JSON."""
    opts = options_of(request)
    psettings, rsettings = plan_settings(opts), realize_settings(opts)
    opts.raise_if_bad()
    data = read_mms()
    body = state().compute.run(tasks.upstream_animation, data, psettings, rsettings)
    return Response(body, mimetype="application/json")


@bp.get("/schema")
def schema():
    """The MMS format as data (converter/mms/schema.py): columns, groups, modes, limits, cameras."""
    return jsonify(_schema())


@functools.cache
def _schema() -> dict:
    return mms_schema()


@bp.get("/dictionary")
def dictionary():
    return jsonify(state().engine.dictionary_json())


@bp.route("/dictionary/<path:gloss>", methods=["GET", "POST"])
def dictionary_sign(gloss: str):
    """One sign alone (a one-row plan), for previews: glb (default), gltf, bvh, json or paths. POST
    with the part `rig`: on a user's avatar."""
    opts = options_of(request)
    fmt = opts.choice("format", "glb", FORMATS)
    rsettings = realize_settings(opts)
    opts.raise_if_bad()
    avatar = avatar_of(request) if request.method == "POST" else None
    s = state()
    ref = s.engine.lookup(gloss)
    body = s.compute.run(tasks.sign, ref, rsettings, fmt, avatar)
    return _with_avatar(_attachment(body, fmt, "sign", []), avatar)


@functools.cache
def _openapi_bytes() -> bytes:
    return OPENAPI.read_bytes()  # a file of the package: read once, not per request


@bp.get("/openapi.json")
def openapi():
    return Response(_openapi_bytes(), mimetype="application/json")
