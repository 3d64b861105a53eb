"""The avatar in the viewer page (web/viewer/), headless Chromium + SwiftShader WebGL2.

Screenshots go to pytest's tmp folder; assertions use pixel statistics of the WebGL canvas
(read back with viewer.pixels()) against the plain background.
"""

from __future__ import annotations

import base64

import numpy as np
import pytest

from converter.avatar import avatar_path, load_avatar_skeleton
from converter.avatar.poses import fist
from converter.gltf import read_accessor, read_gltf

pytestmark = pytest.mark.e2e

BACKGROUND = np.array([0xE9, 0xEC, 0xEF])
SIZE = {"width": 480, "height": 600}


@pytest.fixture(scope="module")
def page(browser, static_server):
    page = browser.new_page(viewport=SIZE)
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(f"{static_server}/web/viewer/index.html?view=full")
    info = page.evaluate("() => viewer.ready")
    assert not errors, errors
    assert len(info["joints"]) == 53 and len(info["morphs"]) == 52
    page.evaluate("() => { document.getElementById('status').style.display = 'none'; }")
    yield page
    page.close()


def pixels(page) -> np.ndarray:
    """(H, W, 3) int RGB of the WebGL canvas (read with viewer.pixels())."""
    got = page.evaluate("() => viewer.pixels()")
    rgba = np.frombuffer(base64.b64decode(got["rgba"]), dtype=np.uint8)
    return rgba.reshape(got["height"], got["width"], 4)[..., :3].astype(int)


def foreground(img: np.ndarray) -> np.ndarray:
    return np.abs(img - BACKGROUND).sum(axis=-1) > 30


def changed(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.abs(a - b).sum(axis=-1) > 30


def at(page, what) -> np.ndarray:
    p = page.evaluate("(w) => viewer.project(w)", what)
    return np.array([p["x"], p["y"]])


def share_near(mask: np.ndarray, centre: np.ndarray, radius: float) -> float:
    """Fraction of the mask's pixels within `radius` pixels of `centre` (x, y)."""
    ys, xs = np.nonzero(mask)
    return float(np.mean(np.hypot(xs - centre[0], ys - centre[1]) < radius)) if len(xs) else 0.0


def eye_centres() -> tuple[np.ndarray, np.ndarray]:
    """World centres of the signer's left (+X) and right eyeballs, from the GLB's eyes primitive."""
    gltf = read_gltf(avatar_path())
    js = gltf.json
    eyes = next(p for p in js["meshes"][0]["primitives"] if js["materials"][p["material"]]["name"] == "eyes")
    pos = read_accessor(gltf, eyes["attributes"]["POSITION"])
    return pos[pos[:, 0] > 0].mean(axis=0), pos[pos[:, 0] < 0].mean(axis=0)


def test_rest_pose_avatar_stands_in_the_middle(page, tmp_path):
    page.evaluate("() => { viewer.reset(); viewer.setView('full'); }")
    page.screenshot(path=str(tmp_path / "rest.png"))
    img = pixels(page)
    fg = foreground(img)
    h, w = fg.shape
    assert 0.08 < fg.mean() < 0.5
    ys, xs = np.nonzero(fg)
    assert abs(xs.mean() - w / 2) < 0.05 * w  # centred, symmetric A-pose
    assert ys.min() < 0.2 * h and ys.max() > 0.85 * h  # head near the top, feet near the bottom
    assert not fg[:, :5].any() and not fg[:, -5:].any()  # nothing touches the sides
    # The suit (dark blue-grey) at the pelvis, skin (red > blue) on the face, background above the head.
    px, py = at(page, "pelvis").astype(int)
    suit = img[py - 2:py + 3, px - 2:px + 3].reshape(-1, 3).mean(axis=0)
    assert suit.max() < 120 and suit[2] > suit[0]
    face = img[tuple(at(page, [0.0, 1.6, 0.12]).astype(int)[::-1])]
    assert face[0] > face[2] + 30
    top = at(page, [0.0, 1.95, 0.0]).astype(int)
    assert not fg[max(top[1], 0), top[0]]


def test_curled_fingers_change_only_the_right_hand(page, tmp_path):
    skel = load_avatar_skeleton()
    page.evaluate("() => { viewer.reset(); viewer.setView('full'); }")
    before = pixels(page)
    hand, tip = at(page, "hand_r"), at(page, "middle_03_r")  # at rest
    page.evaluate("(p) => viewer.setPose(p)", fist(skel, "r"))
    page.screenshot(path=str(tmp_path / "fist_full.png"))
    diff = changed(before, pixels(page))
    reach = 1.5 * np.linalg.norm(tip - hand) + 3
    assert diff.sum() > 30
    assert share_near(diff, (hand + tip) / 2, reach) > 0.98
    assert share_near(diff, at(page, "hand_l"), 3 * reach) == 0.0  # the other hand is untouched

    # Close up: the distal finger segment has left its rest place.
    page.evaluate("() => { viewer.reset(); viewer.frameJoint('middle_01_r', 0.3); }")
    open_hand = pixels(page)
    tips = at(page, "middle_03_r").astype(int)  # at rest
    page.evaluate("(p) => viewer.setPose(p)", fist(skel, "r"))
    page.screenshot(path=str(tmp_path / "fist_close.png"))
    curled = pixels(page)
    diff = changed(open_hand, curled)
    assert diff.mean() > 0.03
    window = (slice(tips[1] - 4, tips[1] + 5), slice(tips[0] - 4, tips[0] + 5))
    assert foreground(open_hand)[window].mean() > 0.9  # the middle finger's last joint, at rest
    assert changed(open_hand, curled)[window].mean() > 0.5  # ... is elsewhere once curled


def test_jaw_open_and_blink_change_mouth_and_both_eyes(page, tmp_path):
    left, right = eye_centres()
    page.evaluate("() => { viewer.reset(); viewer.setView('face'); }")
    rest = pixels(page)
    page.screenshot(path=str(tmp_path / "face_rest.png"))
    eye_l, eye_r = at(page, left.tolist()), at(page, right.tolist())
    eye_gap = np.linalg.norm(eye_l - eye_r)
    mouth = at(page, [0.0, float(left[1]) - 0.085, float(left[2]) + 0.02])

    page.evaluate("() => viewer.setMorphs({jawOpen: 1})")
    page.screenshot(path=str(tmp_path / "face_jaw.png"))
    jaw = changed(rest, pixels(page))
    ys, _ = np.nonzero(jaw)
    assert jaw.sum() > 500
    assert ys.min() > eye_l[1]  # everything that moved is below the eyes
    assert share_near(jaw, mouth, 0.9 * eye_gap) > 0.6

    page.evaluate("() => viewer.setMorphs({jawOpen: 0, eyeBlinkLeft: 1, eyeBlinkRight: 1})")
    page.screenshot(path=str(tmp_path / "face_blink.png"))
    shut = pixels(page)
    blink = changed(rest, shut)
    radius = 0.35 * eye_gap
    assert share_near(blink, eye_l, radius) > 0.25 and share_near(blink, eye_r, radius) > 0.25
    assert share_near(blink, eye_l, radius) + share_near(blink, eye_r, radius) > 0.9
    # Closed lids hide the white of the eyes: bright, unsaturated pixels near the eyes disappear.
    ys, xs = np.mgrid[0:rest.shape[0], 0:rest.shape[1]]
    near_eyes = np.zeros(rest.shape[:2], dtype=bool)
    for eye in (eye_l, eye_r):
        near_eyes |= np.hypot(xs - eye[0], ys - eye[1]) < radius

    def whites(img: np.ndarray) -> int:
        bright = (img.min(axis=-1) > 190) & (img.max(axis=-1) - img.min(axis=-1) < 30)
        return int((bright & near_eyes).sum())

    assert whites(rest) > 30 and whites(shut) < 0.2 * whites(rest)
