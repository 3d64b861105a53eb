"""Our BVH files in three.js's BVHLoader give the joint positions our FK gives (within 0.1 mm)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from converter.bvh import BvhFormat, read_bvh, write_bvh
from converter.motion import Motion
from converter.skeleton import Skeleton
from tests.test_bvh_io import synthetic_bvh

pytestmark = pytest.mark.e2e


@pytest.fixture(scope="module")
def page(browser, static_server):
    p = browser.new_page()
    p.goto(f"{static_server}/tests/pages/bvh_loader.html")
    p.wait_for_function("window.bvhReady === true")
    yield p
    p.close()


def three_positions(page, text: str, frame: int, names) -> tuple[np.ndarray, int]:
    got = page.evaluate("([t, f, n]) => bvhJointPositions(t, f, n)", [text, frame, list(names)])
    return np.array([got["positions"][n] for n in names]), got["frames"]


def ours_in_file_units(motion: Motion, fmt: BvhFormat, frame: int) -> np.ndarray:
    _, p = motion.world()
    order = [motion.skeleton.index(n) for n in fmt.names]
    return p[frame, order] @ fmt.axis_matrix / fmt.unit  # glTF metres -> file axes and units


def random_motion(skel: Skeleton, frames: int = 5, seed: int = 0) -> Motion:
    rng = np.random.default_rng(seed)
    rv = rng.normal(scale=0.4, size=(frames * skel.joint_count, 3))
    rot = Rotation.from_rotvec(rv).as_quat().reshape(frames, -1, 4)
    root = skel.offsets[0] + rng.normal(scale=0.1, size=(frames, 3))
    return Motion(skel, 60.0, rot, root, np.zeros((frames, 52)))


def test_avatar_motion_default_layout(page) -> None:
    m = random_motion(Skeleton.load("assets/avatar/skeleton.json"))
    text = write_bvh(m)
    fmt = read_bvh(text).format
    got, frames = three_positions(page, text, 3, fmt.names)
    assert frames == m.frames
    np.testing.assert_allclose(got * fmt.unit, ours_in_file_units(m, fmt, 3) * fmt.unit, atol=1e-4)


@pytest.mark.parametrize("up,order", [("+Z", "XYZ"), ("+Y", "YXZ")])
def test_other_axes_and_orders(page, up: str, order: str) -> None:
    clip = read_bvh(synthetic_bvh("ZXY", "z", frames=6, seed=4)[0])
    fmt = BvhFormat.for_skeleton(clip.skeleton, up=up, order=order, unit=0.01)
    text = write_bvh(clip.motion, fmt)
    got, _ = three_positions(page, text, 5, fmt.names)
    np.testing.assert_allclose(got * fmt.unit, ours_in_file_units(clip.motion, fmt, 5) * fmt.unit, atol=1e-4)


def test_upstream_rig_position_channels(page, shared_dir) -> None:
    """The upstream rig has position channels below the root. Written additively, three.js agrees with
    us; written as Blender does (absolute), three.js adds OFFSET once more to those joints."""
    clip = read_bvh(shared_dir / "reference/upstream/dictionary/signs/INDEX.bvh")
    fmt = clip.format
    add = fmt.with_(position_mode="additive")
    ours = ours_in_file_units(clip.motion, fmt, 30)
    got, _ = three_positions(page, write_bvh(clip.motion, add), 30, fmt.names)
    np.testing.assert_allclose(got * fmt.unit, ours * fmt.unit, atol=1e-4)
    got_abs, _ = three_positions(page, write_bvh(clip.motion, fmt), 30, fmt.names)
    bone = fmt.names.index("Bone")  # its OFFSET (0, 0, 90 cm) counted twice by three.js
    np.testing.assert_allclose(got_abs[bone] - ours[bone], fmt.offsets[bone], atol=1e-2)
