"""The web build (web/dist after `npm run build`) and the avatar: every page and script the server
serves, the in-page video export modules (web/dist/export/) included, comes from the build, so an
installed package plus the built assets serve everything; nothing is read from web/src or
node_modules at run time.

Every URL maps to a fixed file or into one fixed folder through werkzeug's safe_join; nothing a
request says can reach outside those.
"""

from __future__ import annotations

from pathlib import Path

from flask import Blueprint, current_app, request, send_file, send_from_directory
from werkzeug.exceptions import HTTPException, MethodNotAllowed, NotFound

from .errors import ApiError
from .state import state

bp = Blueprint("web", __name__)
# URL name -> file of the web build (vite --mode export writes them to web/dist/export/).
EXPORT_FILES: dict[str, str | Path] = {n: f"export/{n}"
                                      for n in ("install.js", "mms-export.js", "mediabunny.mjs")}


def _missing(what: str) -> ApiError:
    return ApiError.one(404, f"{what} is not built", code="not-built",
                        hint="run `npm run build` (the web build goes to web/dist/)")


def _dist() -> Path:
    return Path(state().config.web_dist)


def _built(path: Path, name: str):
    """A page of the web build, never cached (a rebuild shows at once); 404 not-built when absent."""
    if not path.is_file():
        raise _missing(name)
    return send_file(path, max_age=0)


def _page(name: str):
    return _built(_dist() / name, name)


@bp.get("/")
def index():
    return _page("index.html")


@bp.get("/mms-player.js")
def widget():
    return _page("mms-player.js")


@bp.get("/render.html")
def render_page():
    return _built(state().config.render_page_path, "render.html")


@bp.get("/assets/avatar.glb")
def avatar():
    path = state().engine.avatar_path
    if not path.is_file():
        raise ApiError.one(404, "the avatar is not built", code="not-built", hint="mms-player avatar build")
    return send_file(path, mimetype="model/gltf-binary", max_age=3600)


@bp.get("/export/<name>")
def export_module(name: str):
    if name not in EXPORT_FILES:
        raise ApiError.one(404, "no such export module", code="not-found", value=name[:100])
    path = _dist() / EXPORT_FILES[name]
    if not path.is_file():
        raise _missing(f"the export module {name}")
    return send_file(path, mimetype="text/javascript", max_age=0)


@bp.get("/<path:name>")
def web_file(name: str):
    """Other files of the build (vite's hashed assets, icons); 404 JSON outside web/dist."""
    if name.startswith("api/"):  # an API route asked with the wrong method, or no such route
        raise _api_miss("/" + name)
    dist = _dist()
    if not dist.is_dir():
        raise _missing("the web player")
    return send_from_directory(dist, name, max_age=3600 if name.startswith("assets/") else 0)


def _api_miss(path: str) -> HTTPException:
    adapter = current_app.url_map.bind_to_environ(request.environ)
    allowed = []
    for method in ("POST", "DELETE"):
        try:
            adapter.match(path, method=method)
            allowed.append(method)
        except HTTPException:
            pass
    return MethodNotAllowed(valid_methods=allowed) if allowed else NotFound()
