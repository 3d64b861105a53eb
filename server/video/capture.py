"""Driving the render page (window.mmsRender) in headless Chromium, frame by frame, into an MP4.

The page is opened at a fixed localhost origin whose every request is answered in-process by the
Flask app (Playwright request interception): no port, no Host header to trust, no request leaving
the machine, and localhost is a secure context (WebCodecs needs one). The page plays the animation
GLB the server made for the job (ANIMATION_PATH, answered from the job's bytes), so nothing is
realised twice. Frame k is drawn by `await mmsRender.seek(k / fps)`: no wall clock, so two renders
give the same frames, and any frame range [start, end) can be rendered alone (a chunk).

Routes: "webcodecs" encodes inside the page (VideoEncoder + mediabunny MP4 muxer, web/src/export/);
"ffmpeg" grabs PNG frames from the canvas and pipes them to ffmpeg's libx264.
"""

from __future__ import annotations

import base64
import queue
import shutil
import subprocess
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from .mp4 import fix_times
from .spec import RenderRequest

ORIGIN = "http://localhost:47913"  # never listened on: requests are answered by the app in-process
PNG_BATCH = 6  # frames grabbed per round trip on the ffmpeg route
LOAD_TIMEOUT_MS = 120_000
_FORWARDED_HEADERS = ("content-type", "accept")
ANIMATION_PATH = "/video-job/animation.glb"  # answered by the driver from the job's GLB, not by the app

Progress = Callable[[int, int], bool]  # (frames done, frames total) -> keep going?


class RenderError(Exception):
    """The page could not render this request (a clear message; not retried)."""


class BrowserCrashError(Exception):
    """The browser died under the job (retried on a fresh browser)."""


class CancelledError(Exception):
    """The job was cancelled or ran out of time."""


@dataclass(frozen=True)
class RenderOutcome:
    duration: float  # the animation's, as the page loaded it
    frames: int  # frames written to this file
    route: str
    seconds: dict = field(default_factory=dict)  # where the time went: load, render, encode, mux


def ffmpeg_exe() -> str:
    """Debian's ffmpeg when installed, else the binary imageio-ffmpeg ships."""
    found = shutil.which("ffmpeg")
    if found:
        return found
    import imageio_ffmpeg

    return imageio_ffmpeg.get_ffmpeg_exe()


def serve_app_in_page(page, app, animation: Callable[[], bytes]) -> None:
    """Answer the page's requests to ORIGIN with the Flask app (ANIMATION_PATH with `animation()`,
    the current job's GLB); abort everything else."""
    client = app.test_client()
    lock = threading.Lock()

    def handle(route, request) -> None:
        url = request.url
        if not url.startswith(ORIGIN + "/"):
            route.abort("blockedbyclient")
            return
        if url == ORIGIN + ANIMATION_PATH:
            route.fulfill(status=200, body=animation(), headers={"content-type": "model/gltf-binary"})
            return
        headers = {k: v for k, v in request.headers.items() if k.lower() in _FORWARDED_HEADERS}
        with lock:
            resp = client.open(url[len(ORIGIN):], method=request.method, headers=headers,
                               data=request.post_data_buffer)
        route.fulfill(status=resp.status_code, body=resp.get_data(),
                      headers={k: v for k, v in resp.headers.items() if k.lower() != "content-length"})

    page.route("**/*", handle)


class RenderPage:
    """The render page with the export module installed, kept open in its browser and reused by the
    jobs (and chunks) that browser renders: each pays only for loading its animation, not for the
    page, the avatar and the shaders again. Any error closes it (the next job opens a fresh one)."""

    def __init__(self, browser, app) -> None:
        self.app_id = id(app)
        self.animation = b""
        self.on_progress: Progress = lambda _done, _total: True
        self.on_write: Callable[[str, int], None] = lambda _b64, _position: None
        self.page = page = browser.new_page(viewport={"width": 1080, "height": 1920})
        try:
            page.set_default_timeout(LOAD_TIMEOUT_MS)
            serve_app_in_page(page, app, lambda: self.animation)
            page.expose_function("mmsExportProgress", lambda done, total: bool(self.on_progress(int(done),
                                                                                                int(total))))
            page.expose_function("mmsExportWrite", lambda b64, position: self.on_write(b64, int(position)))
            page.goto(f"{ORIGIN}/render.html", wait_until="load")
            page.wait_for_function("() => window.mmsRender && window.mmsRender.ready")
            page.evaluate("() => window.mmsRender.ready")
            # Without the muxer (no node_modules) only the ffmpeg route is possible: "auto" then picks it.
            page.add_script_tag(type="module", content=(
                "import { install } from '/export/install.js';"
                "let Mb = null; try { Mb = await import('/export/mediabunny.mjs'); } catch (e) { Mb = null; }"
                "install(Mb); window.__mmsExportReady = true;"))
            page.wait_for_function("() => window.__mmsExportReady === true")
        except BaseException:
            self.close()
            raise

    def load(self, request: RenderRequest) -> dict:
        """The job's animation, size, camera and subtitles loaded -> the page's {duration, rows}."""
        self.page.set_viewport_size({"width": min(request.width, 4096), "height": min(request.height, 4096)})
        self.animation = request.animation
        return self.page.evaluate("(a) => window.mmsRender.load(a)", {
            "animation": ANIMATION_PATH, "options": request.options, "width": request.width,
            "height": request.height, "camera": request.camera, "subtitles": request.subtitles,
        })

    def close(self) -> None:
        try:
            self.page.close()
        except Exception:  # noqa: BLE001 - the browser may be gone
            pass


def render_page(session, app) -> RenderPage:
    """The session's open render page for `app`, opened when there is none."""
    page = session.cache.get("render_page")
    if page is None or page.app_id != id(app) or page.page.is_closed():
        if page is not None:
            page.close()
        page = RenderPage(session.browser(), app)
        session.cache["render_page"] = page
    return page


def drop_render_page(session) -> None:
    page = session.cache.pop("render_page", None)
    if page is not None:
        page.close()


def render_mp4(session, app, request: RenderRequest, out: Path, progress: Progress,
               start: int = 0, end: int | None = None) -> RenderOutcome:
    """Render frames [start, end) of `request` (all of them by default) into the MP4 file `out`
    (which the caller renames into place) in `session`'s browser. Its timestamps start at 0 and its
    first frame is a key frame, so such files join without re-encoding (segments.concat)."""
    end = request.frames if end is None else end
    t0 = time.perf_counter()
    try:
        try:
            rp = render_page(session, app)
            info = rp.load(request)
        except Exception as exc:  # noqa: BLE001 - sorted into crash vs page error below
            raise _classify(session.browser_if_any(), exc, "the render page failed to load") from exc
        seconds = {"load": time.perf_counter() - t0}
        try:
            route = choose_route(rp.page, request)
            if route == "webcodecs":
                seconds.update(_encode_in_page(rp, request, start, end, out, progress))
                fix_times(out)
            else:
                seconds.update(_encode_with_ffmpeg(rp.page, request, start, end, out, progress))
            # The real render page also splits its time: draw (WebGL) vs compose (copying it out).
            split = rp.page.evaluate("() => window.mmsRender.timings || null")
            if split:
                seconds.update({k: float(v) / 1000.0 for k, v in split.items()})
        except (CancelledError, RenderError):
            raise
        except Exception as exc:  # noqa: BLE001
            raise _classify(session.browser_if_any(), exc, "the export failed") from exc
        return RenderOutcome(float(info["duration"]), end - start, route, seconds)
    except BaseException:
        drop_render_page(session)  # a page that failed (or was cancelled mid-encode) is not reused
        raise


def choose_route(page, request: RenderRequest) -> str:
    """"auto" = WebCodecs (the faster here, docs/performance.md) when the browser can encode H.264 at
    this size, else ffmpeg (e.g. a Chromium built without an H.264 encoder)."""
    if request.route != "auto":
        return request.route
    ok = page.evaluate("([w, h, f]) => window.mmsExport.canEncode(w, h, f)",
                       [request.width, request.height, request.fps])
    return "webcodecs" if ok else "ffmpeg"


def _classify(browser, exc: Exception, what: str) -> Exception:
    if isinstance(exc, CancelledError | RenderError | BrowserCrashError):
        return exc
    text = str(exc).lower()
    if browser is None or not browser.is_connected() or "closed" in text or "crash" in text:
        return BrowserCrashError(f"the browser died during the export ({str(exc).splitlines()[0][:200]})")
    message = str(exc).splitlines()[0][:300] if str(exc) else exc.__class__.__name__
    if "cancelled" in message:
        return CancelledError("cancelled")
    return RenderError(f"{what}: {message}")


def _encode_in_page(rp: RenderPage, request: RenderRequest, start: int, end: int, out: Path,
                    progress: Progress) -> dict:
    """The page encodes; the MP4 streams out in 4 MB pieces written at their offsets (bounded memory).
    -> the page's own account of its time (render = seek + draw, encode = frame hand-off, mux)."""
    with open(out, "wb") as f:
        def write(b64: str, position: int) -> None:
            f.seek(position)
            f.write(base64.b64decode(b64))

        rp.on_progress, rp.on_write = progress, write
        try:
            result = rp.page.evaluate("(o) => window.mmsExport.encode(o)",
                                      {"fps": request.fps, "start": start, "frames": end - start})
        finally:
            rp.on_progress, rp.on_write = (lambda _d, _t: True), (lambda _b, _p: None)
        f.truncate(int(result["size"]))
    return {k: float(v) / 1000.0 for k, v in (result.get("ms") or {}).items()}


def ffmpeg_command(request: RenderRequest, out: Path) -> list[str]:
    return [ffmpeg_exe(), "-hide_banner", "-loglevel", "error", "-y",
            "-f", "image2pipe", "-framerate", str(request.fps), "-c:v", "png", "-i", "-",
            "-c:v", "libx264", "-preset", "veryfast", "-crf", "20", "-pix_fmt", "yuv420p",
            "-r", str(request.fps), "-movflags", "+faststart", "-f", "mp4", str(out)]


def _encode_with_ffmpeg(page, request: RenderRequest, first: int, end: int, out: Path,
                        progress: Progress) -> dict:
    """PNG batches from the page; a writer thread feeds ffmpeg while the page draws the next batch.
    -> seconds spent in the page (render + PNG readback) and waiting for ffmpeg at the end."""
    proc = subprocess.Popen(ffmpeg_command(request, out), stdin=subprocess.PIPE,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    batches: queue.Queue[list[str] | None] = queue.Queue(maxsize=2)
    failure: list[BaseException] = []

    def feed() -> None:
        try:
            while (batch := batches.get()) is not None:
                for png in batch:
                    proc.stdin.write(base64.b64decode(png))
            proc.stdin.close()
        except BaseException as exc:  # noqa: BLE001 - reported on the job's thread
            failure.append(exc)
            while batches.get() is not None:  # drain so the producer never blocks
                pass

    writer = threading.Thread(target=feed, name="mms-ffmpeg-feed", daemon=True)
    writer.start()
    frames = end - first
    in_page = 0.0
    try:
        for done in range(0, frames, PNG_BATCH):
            count = min(PNG_BATCH, frames - done)
            t = time.perf_counter()
            pngs = page.evaluate("([s, n, f]) => window.mmsExport.pngFrames(s, n, f)",
                                 [first + done, count, request.fps])
            in_page += time.perf_counter() - t
            batches.put(pngs)
            if failure:
                break
            if not progress(done + count, frames):
                raise CancelledError("cancelled")
        t = time.perf_counter()
        batches.put(None)
        writer.join()
        err = proc.stderr.read().decode("utf-8", "replace")
        if failure or proc.wait() != 0:
            raise RenderError(f"ffmpeg failed: {err.strip()[:300] or failure[0]}")
        return {"render": in_page, "encode": time.perf_counter() - t}
    finally:
        if writer.is_alive():
            batches.put(None)
            writer.join(timeout=5)
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        for stream in (proc.stdin, proc.stderr):
            if stream and not stream.closed:
                stream.close()
