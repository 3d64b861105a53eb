"""The eye model (converter/nonmanual/eyes.py) against the avatar: the pupil followed on the GLB's
eyeballs under the eyeLook* targets points where the model says, and the model inverts itself."""

from __future__ import annotations

import numpy as np
import pygltflib as gl
import pytest
from test_avatar_glb import read

from converter.avatar import avatar_path, load_avatar_skeleton
from converter.face import ARKIT_BLENDSHAPES, FACE_INDEX
from converter.nonmanual import eyes as model

DEG = np.pi / 180


@pytest.fixture(scope="module")
def eyeballs():
    """Eyeball vertices, triangles and eyeLook* position deltas of the avatar GLB."""
    g = gl.GLTF2.load(str(avatar_path()))
    body = next(m for m in g.meshes if m.name == "Body")
    prim = next(p for p in body.primitives if g.materials[p.material].name == "eyes")
    pos = read(g, prim.attributes.POSITION).astype(float)
    tris = read(g, prim.indices).reshape(-1, 3).astype(int)
    deltas = {name: read(g, prim.targets[FACE_INDEX[name]]["POSITION"]).astype(float)
              for name in ARKIT_BLENDSHAPES if name.startswith("eyeLook")}
    return pos, tris, deltas


def pupil_on_mesh(eyeballs, side: str, weights: dict[str, float]) -> np.ndarray:
    """Unit direction from the eyeball's centre to its pupil, the surface point at the centre of the
    eye texture's front projection, carried by the morphed triangle it lies in."""
    pos, tris, deltas = eyeballs
    mine = pos[:, 0] > 0 if side == "left" else pos[:, 0] < 0
    uv_centre = pos[mine].mean(axis=0)  # what the eye texture is centred on (converter/avatar/model.py)
    centre = np.unique(pos[mine], axis=0).mean(axis=0)  # the rotation centre of the targets
    for t in tris[mine[tris].all(axis=1)]:
        a, b, c = pos[t]
        if min(a[2], b[2], c[2]) < uv_centre[2]:
            continue  # the back of the eyeball
        m = np.array([[a[0] - c[0], b[0] - c[0]], [a[1] - c[1], b[1] - c[1]]])
        lam = np.linalg.solve(m, uv_centre[:2] - c[:2])
        bary = np.array([lam[0], lam[1], 1 - lam.sum()])
        if (bary >= -1e-9).all():
            moved = pos[t] + sum(w * deltas[n][t] for n, w in weights.items())
            p = bary @ moved - centre
            return p / np.linalg.norm(p)
    raise AssertionError("no front triangle holds the pupil")


def test_the_avatar_has_no_eye_joints_so_weights_turn_the_eyes() -> None:
    assert not any(load_avatar_skeleton().has_role(r) for r in ("leftEye", "rightEye"))


@pytest.mark.parametrize("side", ["left", "right"])
def test_each_target_alone_turns_the_pupil_as_the_model_says(eyeballs, side: str) -> None:
    cols = model.columns(side)
    for direction, col in cols.items():
        for w in (0.25, 0.5, 1.0):
            face = np.zeros((1, 52))
            face[0, col] = w
            want = model.pupil(side, face)[0]
            got = pupil_on_mesh(eyeballs, side, {ARKIT_BLENDSHAPES[col]: w})
            assert np.degrees(np.arccos(min(1.0, want @ got))) < 0.5, (side, direction, w)


@pytest.mark.parametrize("side", ["left", "right"])
def test_any_gaze_in_range_maps_to_weights_that_point_the_mesh_there(eyeballs, side: str) -> None:
    """Weights from the model's inverse, applied to the GLB's targets: the pupil points at the asked
    direction (targets add linearly, so two of them together are exact too)."""
    rng = model.angle_range(side)
    worst = 0.0
    for yaw in np.linspace(-rng["right"], rng["left"], 7):
        for pitch in np.linspace(-rng["down"], rng["up"], 5):
            w = model.weights_from_angles(side, np.array([yaw]), np.array([pitch]))
            got = pupil_on_mesh(eyeballs, side, {ARKIT_BLENDSHAPES[c]: float(v[0]) for c, v in w.items()})
            worst = max(worst, np.degrees(np.arccos(min(1.0, got @ model.direction(yaw, pitch)))))
    assert worst < 0.5


def test_inverse_and_forward_agree_and_clip_to_the_range() -> None:
    rng = np.random.default_rng(3)
    yaw = rng.uniform(-25, 25, 200) * DEG
    pitch = rng.uniform(-25, 18, 200) * DEG
    for side in ("left", "right"):
        face = np.zeros((200, 52))
        for col, w in model.weights_from_angles(side, yaw, pitch).items():
            face[:, col] = w
        y, p = model.angles_from_weights(side, face)
        assert np.abs(y - yaw).max() < 1e-9 and np.abs(p - pitch).max() < 1e-9
        assert face.min() >= 0 and face.max() <= 1
    far = model.weights_from_angles("left", np.array([80 * DEG]), np.array([-80 * DEG]))
    assert max(float(v[0]) for v in far.values()) == 1.0  # beyond the range: the eye's extreme


def test_eye_offsets_match_the_avatar_eyeballs(eyeballs) -> None:
    pos = eyeballs[0]
    _, rest = load_avatar_skeleton().rest_world()
    head = rest[load_avatar_skeleton().index("head")]
    assert head[1] == pytest.approx(model.AVATAR_HEAD_HEIGHT, abs=1e-4)
    for side, mine in (("left", pos[:, 0] > 0), ("right", pos[:, 0] < 0)):
        centre = np.unique(pos[mine], axis=0).mean(axis=0)
        assert np.abs(centre - head - model.EYE_OFFSET[side]).max() < 2e-4
