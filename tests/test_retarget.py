"""Retargeting by rest-pose alignment: round trips, role bone directions, unroled joints, hips, face."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from converter.bvh import read_bvh, write_bvh
from converter.motion import Annotation, Motion
from converter.retarget import SUCCESSORS, hip_height, retarget, shared_roles
from converter.skeleton import Skeleton
from tests.test_bvh_io import synthetic_bvh

AVATAR = Path(__file__).resolve().parent.parent / "assets" / "avatar" / "skeleton.json"


@pytest.fixture(scope="module")
def avatar() -> Skeleton:
    return Skeleton.load(AVATAR)


@pytest.fixture(scope="module")
def upstream(shared_dir: Path):
    return read_bvh(shared_dir / "reference" / "upstream" / "dictionary" / "signs" / "INDEX.bvh")


def random_pose(skel: Skeleton, frames: int = 6, seed: int = 0, scale: float = 0.5) -> Motion:
    """Every role joint turned at random (unroled joints at rest), the root moved a little."""
    rng = np.random.default_rng(seed)
    rot = skel.rest_pose(frames)
    idx = [skel.index(j) for j in skel.roles.values()]
    rv = rng.normal(scale=scale, size=(frames * len(idx), 3))
    rot[:, idx] = Rotation.from_rotvec(rv).as_quat().reshape(frames, len(idx), 4)
    root = skel.offsets[0] + rng.normal(scale=0.05, size=(frames, 3))
    face = rng.uniform(size=(frames, 52))
    return Motion(skel, 60.0, rot, root, face, (Annotation(1, "INDEX", 0.0, 0.05),))


def bone_directions(m: Motion) -> np.ndarray:
    _, p = m.world()
    d = p[:, 1:] - p[:, m.skeleton.parents[1:]]
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def angle_deg(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    cos = (a * b).sum(-1) / np.linalg.norm(a, axis=-1) / np.linalg.norm(b, axis=-1)
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


def role_bone_errors(src: Motion, tgt: Motion) -> np.ndarray:
    """Angle (T, R) between each shared role's bone (joint -> next shared role) on both rigs, for bones
    that are one joint long on both (the upstream hand -> middle finger runs over a metacarpal that
    bends on its own, so that vector is not the hand's)."""
    roles = shared_roles(src.skeleton, tgt.skeleton)
    _, ps = src.world()
    _, pt = tgt.world()
    out = []
    for r in roles:
        succ = next((s for s in SUCCESSORS.get(r, []) if s in roles), None)
        direct = (
            all(
                sk.names[sk.parents[sk.role_index(succ)]] == sk.roles[r]
                for sk in (src.skeleton, tgt.skeleton)
            )
            if succ
            else False
        )
        if not direct:
            continue
        vs = ps[:, src.skeleton.role_index(succ)] - ps[:, src.skeleton.role_index(r)]
        vt = pt[:, tgt.skeleton.role_index(succ)] - pt[:, tgt.skeleton.role_index(r)]
        out.append(angle_deg(vs, vt))
    return np.stack(out, axis=1)


def test_synthetic_rig_to_avatar_and_back(avatar: Skeleton) -> None:
    src = read_bvh(synthetic_bvh()[0]).skeleton  # Mixamo-style names, no fingers, no legs
    m = random_pose(src)
    there = retarget(m, avatar)
    back = retarget(there, src)
    assert angle_deg(bone_directions(back), bone_directions(m)).max() < 0.5
    assert role_bone_errors(m, there).max() < 0.5
    np.testing.assert_allclose(back.root_translation, m.root_translation, atol=1e-9)


def test_upstream_rig_to_avatar_and_back_keeps_every_bone(upstream, avatar: Skeleton) -> None:
    m = random_pose(upstream.skeleton, seed=1)
    there = retarget(m, avatar)
    back = retarget(there, upstream.skeleton)
    err = angle_deg(bone_directions(back), bone_directions(m))
    assert err.max() < 0.5  # fingers included
    np.testing.assert_allclose(back.face, m.face)
    assert back.annotations == m.annotations and there.fps == 60.0


def test_real_clip_keeps_role_bones_and_wrist_direction(upstream, avatar: Skeleton) -> None:
    src = upstream.motion  # INDEX moves the metacarpals too: their bend lands on the avatar's fingers
    there = retarget(src, avatar)
    assert role_bone_errors(src, there).max() < 0.5
    _, ps = src.world()
    _, pt = there.world()
    for side in ("left", "right"):
        s_vec = (
            ps[:, src.skeleton.role_index(side + "Hand")] - ps[:, src.skeleton.role_index(side + "UpperArm")]
        )
        t_vec = pt[:, avatar.role_index(side + "Hand")] - pt[:, avatar.role_index(side + "UpperArm")]
        assert angle_deg(s_vec, t_vec).max() < 5.0  # arms of other proportions: same direction, roughly


def test_hips_translation_scales_with_hip_height(upstream, avatar: Skeleton) -> None:
    src = upstream.skeleton
    m = Motion.rest(src, frames=2)
    root = m.root_translation.copy()
    root[1] += [0.10, -0.05, 0.02]
    m = m.with_(root_translation=root)
    there = retarget(m, avatar)
    _, pt = there.world()
    hips = avatar.role_index("hips")
    ratio = hip_height(avatar) / hip_height(src)
    np.testing.assert_allclose(pt[1, hips] - pt[0, hips], np.array([0.10, -0.05, 0.02]) * ratio, atol=1e-9)
    assert 0.7 < ratio < 1.1


def test_same_rig_is_identity(upstream) -> None:
    other = Skeleton.from_dict(upstream.skeleton.to_dict())  # an equal rig, another object
    again = retarget(upstream.motion, other)
    np.testing.assert_allclose(again.world()[1], upstream.motion.world()[1], atol=1e-6)  # offsets: 7 digits


def test_write_bvh_on_another_rig_retargets(upstream, avatar: Skeleton) -> None:
    m = retarget(upstream.motion, avatar)
    text = write_bvh(m, upstream.format)  # avatar motion, upstream rig layout
    back = read_bvh(text)
    assert back.format.names == upstream.format.names and back.format.channels == upstream.format.channels
    assert role_bone_errors(back.motion, m).max() < 0.5


def test_no_shared_roles_is_a_clear_error(avatar: Skeleton) -> None:
    bare = Skeleton(
        ("a", "b"), np.array([-1, 0]), np.zeros((2, 3)) + [0, 1, 0], np.tile([0, 0, 0, 1.0], (2, 1))
    )
    with pytest.raises(ValueError, match="share no roles"):
        retarget(Motion.rest(bare), avatar)
