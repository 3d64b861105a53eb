"""Another avatar in the browser: `<mms-player avatar="URL">` with a small VRM-named GLB built here
(no fingers, no face), a Mixamo-named one, an avatar URL that is not a GLB, and the editor's picker."""

from __future__ import annotations

import json

import numpy as np
import pytest
from test_web_support import live_server, other_origin, page_on, web_build  # noqa: F401  (fixtures)

from tests.gltf_build import build_humanoid, glb_bytes, mixamo_name

pytestmark = pytest.mark.e2e

MMS = "maingloss,duration,transition\nINDEX,0.6,0.2\nNICHT,0.6,0.2\n"

PAGE = """<!doctype html>
<html><head><meta charset="utf-8"><title>avatars</title></head>
<body style="margin:0;background:#fff">
<mms-player id="vrm" server="{server}" avatar="vrm-named.glb" style="width:240px;height:320px"></mms-player>
<mms-player id="mixamo" server="{server}" avatar="mixamo.glb" style="width:240px;height:320px"></mms-player>
<mms-player id="bad" server="{server}" avatar="not-an-avatar.txt" style="width:240px"></mms-player>
<script type="module">
  import '{server}/mms-player.js';
  window.events = [];
  for (const id of ['vrm', 'mixamo', 'bad']) {{
    const el = document.getElementById(id);
    for (const type of ['ready', 'error', 'warning']) {{
      el.addEventListener(type, (e) => window.events.push({{id, type, detail: e.detail}}));
    }}
    el.setAttribute('mms', {mms});
  }}
</script>
</body></html>
"""


@pytest.fixture
def page(browser, live_server, other_origin):  # noqa: F811
    base, folder = other_origin
    (folder / "vrm-named.glb").write_bytes(glb_bytes(build_humanoid(fingers=False, mesh=True, rest_seed=5)))
    (folder / "mixamo.glb").write_bytes(glb_bytes(build_humanoid(mixamo_name, root_scale=0.01, mesh=True)))
    (folder / "not-an-avatar.txt").write_text("hello, I am text")
    html = PAGE.format(server=live_server, mms=json.dumps(MMS))
    (folder / "avatars.html").write_text(html, encoding="utf-8")
    ready = ("window.events.filter((e) => e.type === 'ready').length === 2 && "
             "window.events.some((e) => e.id === 'bad' && e.type === 'error')")
    with page_on(browser, f"{base}/avatars.html", (760, 340), ready) as page:
        yield page


def _path(page, id_: str, joint: str, times: list[float]) -> np.ndarray:
    out = []
    for t in times:
        out.append(page.evaluate(f"""() => {{ const el = document.getElementById('{id_}');
            el.currentTime = {t}; return el._player.jointWorldPosition('{joint}'); }}"""))
    assert all(p is not None for p in out), (id_, joint)
    return np.array(out)


def test_widget_plays_an_mms_on_a_second_avatar(page):
    for id_, hand in (("vrm", "rightHand"), ("mixamo", "mixamorig:RightHand")):
        duration = page.evaluate(f"document.getElementById('{id_}').duration")
        assert duration > 1.0
        p = _path(page, id_, hand, list(np.linspace(0, duration, 7)))
        assert np.ptp(p, axis=0).max() > 0.05, (id_, p)  # the hand signs
        # the bones bound: no animated joint of the answer is missing on the avatar
        assert page.evaluate(f"document.getElementById('{id_}')._player.missingNodes.length") == 0


def test_an_avatar_without_fingers_or_face_plays_with_warnings(page):
    warnings = page.evaluate("window.events.filter((e) => e.id === 'vrm' && e.type === 'warning')"
                             ".flatMap((e) => e.detail.warnings)")
    assert any("finger" in w for w in warnings), warnings
    assert any("face blendshapes" in w for w in warnings), warnings
    assert page.evaluate("document.getElementById('vrm').warnings.length") >= 2


def test_an_avatar_url_that_is_not_a_glb_is_a_clear_error(page):
    (err,) = [e for e in page.evaluate("window.events") if e["id"] == "bad" and e["type"] == "error"]
    message = err["detail"]["errors"][0]["message"]
    assert "not-an-avatar.txt" in message and "not a GLB" in message, message
    shown = page.evaluate("document.getElementById('bad').shadowRoot.querySelector('.error').textContent")
    assert "not a GLB" in shown


def test_editor_avatar_picker_plays_on_the_chosen_avatar(browser, live_server, tmp_path):  # noqa: F811
    avatar = tmp_path / "my-avatar.vrm"
    avatar.write_bytes(glb_bytes(build_humanoid(mesh=True, extension="VRMC_vrm")))
    page = browser.new_page(viewport={"width": 1280, "height": 800})
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(f"{live_server}/")
    page.wait_for_function("window.mmsEditor && window.mmsEditor.player.avatar")
    page.evaluate(f"window.mmsEditor.setText({json.dumps(MMS)})")
    page.wait_for_function("Number(document.body.dataset.realized || 0) >= 1", timeout=30_000)
    before = int(page.evaluate("document.body.dataset.realized"))
    page.set_input_files("#avatar-input", str(avatar))
    page.wait_for_function(f"document.body.dataset.avatar === 'my-avatar.vrm' && "
                           f"Number(document.body.dataset.realized) > {before}", timeout=30_000)
    hands = []
    for t in (0.3, 0.9, 1.4):
        hands.append(page.evaluate(f"(() => {{ const p = window.mmsEditor.player; p.seek({t}); "
                                   "return p.jointWorldPosition('rightHand'); })()"))
    assert all(h is not None for h in hands) and np.ptp(np.array(hands), axis=0).max() > 0.05
    assert page.evaluate("window.mmsEditor.player.missingNodes.length") == 0
    page.select_option("#avatar-choice", "")  # back to the built-in avatar
    page.wait_for_function("document.body.dataset.avatar === ''", timeout=30_000)
    assert page.evaluate("window.mmsEditor.player.jointWorldPosition('hand_r')") is not None
    page.close()
    assert not errors, errors
