"""The web avatar's draw passes change no pixel (converter/avatar/web.py, issue 15).

Real Chromium (software WebGL) plays the same MMS in `<mms-player>` twice: once with the committed
web avatar (assets/avatar/avatar.web.glb: the still part of the body split off, triangles reordered)
and once with the web avatar as it was before those passes (`web_avatar_glb(avatar.glb,
draw_passes=False)`, served in its place by routing the page's `/assets/avatar.glb` request). At poses
of fingerspelling, facial expressions and a two-handed sign, from the front, three-quarter and hands
cameras, in a close-up of the face, and looking into the right sleeve's cuff and down into the collar
(where the suit's inside shows: a pass that culls it would be seen here), the two frames are compared
pixel by pixel.

Tolerance. The passes draw the same triangles with the same vertex values, and a morph adds exactly
zero to a vertex no target moves, so depth-tested opaque surfaces make the same pixels but for two
roundings: the still part runs another shader program (no morph code), whose arithmetic may round a
vertex 1 ulp differently, and where two surfaces cross (a fold of the suit, a lip) their depths are
equal in the depth buffer along the crossing, where the order of the triangles picks the one drawn.
Either moves single multisamples: isolated pixels or one-pixel lines change. A dropped or moved
triangle uncovers an area. So: no pixel that differs by more than MAX_LEVELS in a channel may have
BLOB or more such neighbours (of its 8), at most MAX_SHARE of a frame's pixels may differ by more,
and at most MAX_SHARE_ANY at all. Measured in the 32 frames of the first four views: at most 5
isolated pixels (a 3-pixel line on the suit) differ, by 3-37 levels; in all 48 on another machine, at
most 1 pixel a frame. The instrument is checked too: the old avatar less one skin triangle of the
nose (12 pixels in the face close-up) fails the first rule, and a suit culled but within 8 cm of its
openings (its inside copied there only) left areas of 9-302 pixels in the cuff views.
"""

from __future__ import annotations

import base64

import numpy as np
import pytest
from test_web_support import (  # noqa: F401  (fixtures)
    CANVAS_PIXELS_JS,
    example,
    live_server,
    one_widget_page,
    other_origin,
    page_on,
    web_build,
)

from converter.avatar import avatar_path
from converter.avatar.web import web_avatar_glb
from converter.gltf import detach, glb, read_glb
from converter.gltf.passes import meshopt_compress, quantise_meshes

pytestmark = pytest.mark.e2e

SIZE = 360  # px, square
FACE_SPAN = 0.24  # metres the face close-up shows across
# example -> times (s): letters and numbers, the face's expressions (morph targets), two hands
POSES = {
    "FingerAlphabet.mms.csv": [5.6, 18.2, 34.4],
    "emotions.mms.csv": [1.2, 2.2, 3.2],
    "HandsRelocAndScaled-NICHT-X3.mms.csv": [0.77, 3.64],
}
VIEWS = ("front", "three-quarter", "hands", "face", "cuff", "collar")
MAX_LEVELS = 2  # of 255, per channel
BLOB = 3  # differing neighbours that make a differing pixel part of an area
MAX_SHARE = 0.0001  # of a frame's pixels that may differ by more than MAX_LEVELS (13 of 360 x 360)
MAX_SHARE_ANY = 0.0005  # ... that may differ at all

# The frame at t from a camera preset, or from the front preset's position narrowed onto the head
# ("face"), or from beside the right hand into the sleeve's opening ("cuff"), or from above the chest
# down into the collar ("collar"), read back in the same task; the count of non-zero face weights.
FRAME_JS = """({t, view, span}) => {
  /* canvasPixels */
  const p = document.getElementById('w')._player;
  p.pause();
  p.setCamera(['face', 'cuff', 'collar'].includes(view) ? 'front' : view);
  p.seek(t);
  const cam = p.camera, fov = cam.fov;
  const joint = (name) => { const [x, y, z] = p.jointWorldPosition(name); return {x, y, z}; };
  const aim = (at, width) => {
    cam.fov = 2 * Math.atan(width / 2 / cam.position.distanceTo(at)) * 180 / Math.PI;
    cam.updateProjectionMatrix();
    cam.lookAt(at.x, at.y, at.z);
  };
  if (view === 'face') {
    const h = joint('head');
    aim({x: h.x, y: h.y + 0.05, z: h.z + 0.03}, span);
  } else if (view === 'cuff') { // past the hand, off the forearm's axis, back at the wrist
    const w = joint('hand_r'), e = joint('lowerarm_r');
    const d = [w.x - e.x, w.y - e.y, w.z - e.z];
    const n = Math.hypot(...d);
    const [dx, dy, dz] = d.map((v) => v / n);
    cam.position.set(w.x + 0.22 * dx, w.y + 0.22 * dy + 0.06, w.z + 0.22 * dz + 0.12);
    aim(w, 0.2);
  } else if (view === 'collar') {
    const c = joint('neck_01');
    cam.position.set(c.x, c.y + 0.45, c.z + 0.3);
    aim(c, 0.3);
  }
  p.render();
  const pixels = canvasPixels(p.canvas);
  let morphs = 0;
  p.avatar.traverse((o) => {
    if (o.morphTargetInfluences) morphs += o.morphTargetInfluences.filter((w) => w > 0.05).length;
  });
  cam.fov = fov; cam.updateProjectionMatrix();
  return {...pixels, morphs};
}""".replace("/* canvasPixels */", CANVAS_PIXELS_JS)


def _old_avatar() -> bytes:
    return web_avatar_glb(avatar_path().read_bytes(), draw_passes=False)


def _old_avatar_without_the_nose_tip() -> bytes:
    """The old web avatar less one skin triangle: the one at the tip of the nose (frontmost)."""
    doc = detach(read_glb(avatar_path().read_bytes()))
    skin = doc.json["meshes"][0]["primitives"][0]
    pos = skin["attributes"]["POSITION"].values()
    tris = skin["indices"].stored.reshape(-1, 3)
    head = pos[tris].mean(axis=1)
    tip = int(np.argmax(np.where(head[:, 1] > 1.4, head[:, 2], -np.inf)))
    skin["indices"].array = np.delete(tris, tip, axis=0).reshape(-1, 1)
    quantise_meshes(doc)
    meshopt_compress(doc)
    return glb(doc)


def _frame(page, t: float, view: str) -> tuple[np.ndarray, int]:
    r = page.evaluate(FRAME_JS, {"t": t, "view": view, "span": FACE_SPAN})
    rgba = np.frombuffer(base64.b64decode(r["b64"]), np.uint8).reshape(r["height"], r["width"], 4)
    return rgba[..., :3].astype(int), r["morphs"]


def _differing(a: np.ndarray, b: np.ndarray) -> tuple[int, int, int]:
    """(pixels differing at all, by more than MAX_LEVELS in a channel, and of those the ones with at
    least BLOB such neighbours)."""
    levels = np.abs(a - b).max(axis=2)
    big = np.pad(levels > MAX_LEVELS, 1)
    h, w = levels.shape
    neighbours = sum(big[1 + dy:1 + dy + h, 1 + dx:1 + dx + w].astype(int)
                     for dy in (-1, 0, 1) for dx in (-1, 0, 1) if dy or dx)
    area = big[1:-1, 1:-1] & (neighbours >= BLOB)
    return int((levels > 0).sum()), int(big.sum()), int(area.sum())


@pytest.fixture(scope="module")
def avatars():
    return {"old": _old_avatar(), "dropped": _old_avatar_without_the_nose_tip()}


@pytest.fixture(scope="module", params=list(POSES), ids=lambda name: name.split(".")[0])
def pages(request, browser, live_server, other_origin, avatars):  # noqa: F811
    """(page with the committed web avatar, page with the old one, page with the old one less a triangle)."""
    base, folder = other_origin
    name = f"draw-{request.param.split('.')[0]}.html"
    html = one_widget_page(live_server, example(request.param), SIZE)
    (folder / name).write_text(html, encoding="utf-8")
    ready = "window.events.some((e) => e.type === 'ready' || e.type === 'error')"
    opened = []
    try:
        for avatar in (None, avatars["old"], avatars["dropped"]):
            cm = _Page(browser, f"{base}/{name}", ready, avatar)
            opened.append((cm, cm.__enter__()))
        for _, page in opened:
            assert page.evaluate("window.events.map((e) => e.type)") == ["ready"]
        yield [page for _, page in opened], POSES[request.param]
    finally:
        for cm, _ in reversed(opened):
            cm.__exit__(None, None, None)


class _Page:
    """page_on with the avatar request answered by `avatar` (bytes), or by the server when None."""

    def __init__(self, browser, url: str, ready: str, avatar: bytes | None) -> None:
        self.browser, self.url, self.ready, self.avatar = browser, url, ready, avatar

    def __enter__(self):
        routed = _Routed(self.browser, self.avatar)
        self.cm = page_on(routed, self.url, (SIZE, SIZE), self.ready, timeout=120_000)
        return self.cm.__enter__()

    def __exit__(self, *exc):
        return self.cm.__exit__(*exc)


class _Routed:
    """A browser whose new pages get the avatar from `avatar` (bytes) when given."""

    def __init__(self, browser, avatar: bytes | None) -> None:
        self.browser, self.avatar = browser, avatar

    def new_page(self, **kwargs):
        page = self.browser.new_page(**kwargs)
        if self.avatar is not None:
            body = self.avatar
            page.route("**/assets/avatar.glb",
                       lambda route: route.fulfill(body=body, content_type="model/gltf-binary"))
        return page


def test_the_draw_passes_change_no_pixel(pages):
    (new, old, _), times = pages
    diffs, faces = {}, 0
    for t in times:
        for view in VIEWS:
            a, morphs = _frame(new, t, view)
            b, _ = _frame(old, t, view)
            assert a.std() > 10, (t, view)  # a frame with something in it
            diffs[(t, view)] = _differing(a, b)
            faces += morphs
    assert faces > 0  # some of the poses move the face
    assert max(area for _, _, area in diffs.values()) == 0, diffs
    assert max(big for _, big, _ in diffs.values()) <= MAX_SHARE * SIZE * SIZE, diffs
    assert max(n for n, _, _ in diffs.values()) <= MAX_SHARE_ANY * SIZE * SIZE, diffs


def test_the_comparison_sees_one_dropped_triangle(pages):
    (_, old, dropped), times = pages
    a, _ = _frame(old, times[0], "face")
    b, _ = _frame(dropped, times[0], "face")
    assert _differing(a, b)[2] > 0
