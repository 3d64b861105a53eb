"""The suit's cuffs in the browser: posed, no skin shows through the sleeves (issue 15).

Real Chromium (software WebGL) plays fingerspelling and numbers in `<mms-player camera="hands">`; at
poses where the old avatar's cuffs broke, the hands camera is narrowed onto each wrist. Every
material is drawn as one flat colour (skin red, suit blue), then once more with the skin's depth
pushed PUSH metres away from the camera (its pixels stay where they are): a pixel that turns from
skin to suit is skin less than PUSH in front of the suit, i.e. skin poking through the cloth. Before
the fix (converter/avatar/cuffs.py) these poses showed 40-650 such pixels at the cuff; now none.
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

pytestmark = pytest.mark.e2e

SIZE = 320  # px, square
SPAN = 0.22  # metres the close-up shows across, at the wrist
WRIST_RADIUS = 0.06  # metres around the wrist joint that are counted (the cuff, not the fingertips)
PUSH = 0.005  # metres
MAX_POKE = 3  # pixels per close-up (rasterisation at a silhouette may flip one or two)
# (example, times in s) with the right wrist bent or rolled: fists, spread and pinched letters, numbers
POSES = {
    "FingerAlphabet.mms.csv": [5.6, 9.2, 12.8, 18.2, 27.2, 34.4, 47.0],
    "Numbers-20-99.mms.csv": [2.1, 13.53, 28.75, 40.18],
    "HandsRelocAndScaled-NICHT-X3.mms.csv": [0.77, 3.64, 3.93],
}

# Flat colours per material (emissive only: no lighting changes them) and a depth push on the skin
# (vertex shader: the depth of the point `depthPush` farther along the view ray; x, y unchanged).
FLAT_JS = """() => {
  const p = document.getElementById('w')._player;
  window.depthPush = { value: 0 };
  const flat = { skin: [1, 0, 0], suit: [0, 0, 1] };
  p.avatar.traverse((o) => {
    if (!o.isMesh) return;
    for (const m of [].concat(o.material)) {
      const c = flat[m.name] || [0, 1, 0];
      m.color.setRGB(0, 0, 0);
      m.emissive.setRGB(c[0], c[1], c[2]);
      m.metalness = 0; m.roughness = 1; m.vertexColors = false; m.map = null;
      if (m.name === 'skin') {
        m.onBeforeCompile = (shader) => {
          shader.uniforms.depthPush = window.depthPush;
          shader.vertexShader = 'uniform float depthPush;\\n' + shader.vertexShader.replace(
            '#include <project_vertex>',
            `#include <project_vertex>
             vec3 away = mvPosition.xyz + normalize(mvPosition.xyz) * depthPush;
             vec4 pushed = projectionMatrix * vec4(away, 1.0);
             gl_Position.z = pushed.z / pushed.w * gl_Position.w;`);
        };
        m.customProgramCacheKey = () => 'depth-push';
      }
      m.needsUpdate = true;
    }
  });
}"""

# The pose at t, the hands camera narrowed onto a joint (same position, aimed at it), read back in the
# same task; the camera is restored afterwards.
CLOSE_UP_JS = """({t, joint, span, push}) => {
  /* canvasPixels */
  const p = document.getElementById('w')._player;
  window.depthPush.value = push;
  p.seek(t);
  const cam = p.camera, fov = cam.fov;
  const [x, y, z] = p.jointWorldPosition(joint);
  const dist = cam.position.distanceTo({x, y, z});
  cam.fov = 2 * Math.atan(span / 2 / dist) * 180 / Math.PI;
  cam.updateProjectionMatrix();
  cam.lookAt(x, y, z);
  p.render();
  const pixels = canvasPixels(p.canvas);
  cam.fov = fov; cam.updateProjectionMatrix(); p.setCamera('hands'); p.render();
  return pixels;
}""".replace("/* canvasPixels */", CANVAS_PIXELS_JS)


def _close_up(page, t: float, joint: str, push: float) -> np.ndarray:
    r = page.evaluate(CLOSE_UP_JS, {"t": t, "joint": joint, "span": SPAN, "push": push})
    rgba = np.frombuffer(base64.b64decode(r["b64"]), np.uint8).reshape(r["height"], r["width"], 4)
    return rgba[..., :3].astype(int)


def _skin_suit(img: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Masks of the flat skin (red) and suit (blue) pixels; blended edge pixels are neither."""
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    return (r > g + 60) & (r > b + 60), (b > r + 60) & (b > g + 60)


def _near_wrist() -> np.ndarray:
    yy, xx = np.mgrid[:SIZE, :SIZE]
    radius = SIZE * WRIST_RADIUS / SPAN
    return (yy - SIZE / 2) ** 2 + (xx - SIZE / 2) ** 2 < radius**2


def _poke(page, t: float, joint: str, push: float = PUSH) -> tuple[int, int, int]:
    """(skin pixels less than `push` in front of the suit, skin pixels, suit pixels) near the wrist."""
    near = _near_wrist()
    skin, suit = _skin_suit(_close_up(page, t, joint, 0.0))
    _, suit_pushed = _skin_suit(_close_up(page, t, joint, push))
    return int((skin & suit_pushed & near).sum()), int((skin & near).sum()), int((suit & near).sum())


@pytest.fixture(scope="module", params=list(POSES), ids=lambda name: name.split(".")[0])
def signing(request, browser, live_server, other_origin):  # noqa: F811
    base, folder = other_origin
    html = one_widget_page(live_server, example(request.param), SIZE, camera="hands")
    (folder / "cuffs.html").write_text(html, encoding="utf-8")
    ready = "window.events.some((e) => e.type === 'ready' || e.type === 'error')"
    with page_on(browser, f"{base}/cuffs.html", (SIZE, SIZE), ready, timeout=120_000) as page:
        assert page.evaluate("window.events.map((e) => e.type)") == ["ready"]
        page.evaluate(FLAT_JS)
        yield page, POSES[request.param]


def test_no_skin_pokes_through_the_cuffs(signing):
    page, times = signing
    pokes = {}
    for t in times:
        for joint in ("hand_r", "hand_l"):
            poke, skin, suit = _poke(page, t, joint)
            assert skin > 500 and suit > 500, (t, joint, skin, suit)  # the close-up shows hand and sleeve
            pokes[(t, joint)] = poke
    assert max(pokes.values()) <= MAX_POKE, pokes


def test_the_depth_push_finds_skin_in_front_of_the_suit(signing):
    # The instrument works: pushed 30 cm back, skin in front of the sleeve or body goes behind the suit.
    page, times = signing
    assert sum(_poke(page, t, joint, push=0.3)[0] for t in times for joint in ("hand_r", "hand_l")) > 100
