"""BVH reading and writing: channel orders, axes, units, round trips (synthetic and upstream files)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from converter.bvh import BvhError, BvhFormat, read_bvh, write_bvh
from converter.bvh.reader import euler_to_quat
from converter.motion import Motion
from converter.skeleton import Skeleton

# A small humanoid (file units, Y up, signer facing +Z, left +X): root, hips, spine, head, two arms.
JOINTS = [  # name, parent, offset (cm, Y up)
    ("Hips", None, (0.0, 95.0, 0.0)),
    ("Spine", "Hips", (0.0, 12.0, 0.0)),
    ("Neck", "Spine", (0.0, 40.0, -2.0)),
    ("Head", "Neck", (0.0, 10.0, 1.0)),
    ("LeftArm", "Spine", (18.0, 35.0, 0.0)),
    ("LeftForeArm", "LeftArm", (28.0, 0.0, 0.0)),
    ("LeftHand", "LeftForeArm", (25.0, 0.0, 1.0)),
    ("RightArm", "Spine", (-18.0, 35.0, 0.0)),
    ("RightForeArm", "RightArm", (-28.0, 0.0, 0.0)),
    ("RightHand", "RightForeArm", (-25.0, 0.0, 1.0)),
]
ENDS = {"Head": (0.0, 20.0, 0.0), "LeftHand": (8.0, 0.0, 0.0), "RightHand": (-8.0, 0.0, 0.0)}
_MATRIX = {  # glTF -> file axes for the two layouts
    "y": np.eye(3),
    "z": np.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]]),  # Blender: (x, y, z)_gltf -> (x, -z, y)
    "y-back": np.diag([-1.0, 1.0, -1.0]),  # Y up, the signer facing -Z (left -X)
}


def synthetic_bvh(
    order: str = "ZXY",
    up: str = "y",
    scale: float = 1.0,
    frames: int = 7,
    seed: int = 0,
    root_positions: bool = True,
) -> tuple[str, np.ndarray]:
    """BVH text and the reference joint positions (frames, J, 3) in glTF metres computed here with plain
    matrices (BVH semantics: local = T(offset) R_a R_b R_c for channels a b c)."""
    rng = np.random.default_rng(seed)
    M = _MATRIX[up]
    names = [j[0] for j in JOINTS]
    offs = np.array([M @ np.array(j[2]) for j in JOINTS]) * scale
    offs = offs.round(6)  # as printed
    angles = rng.uniform(-50, 50, size=(frames, len(JOINTS), 3)).round(6)
    root = (offs[0] + rng.uniform(-5, 5, size=(frames, 3)) * scale).round(6)
    lines = ["HIERARCHY"]

    def emit(i: int, depth: int) -> None:
        pad = "  " * depth
        name, parent, _ = JOINTS[i]
        lines.append(f"{pad}{'ROOT' if parent is None else 'JOINT'} {name}")
        lines.append(f"{pad}{{")
        lines.append(f"{pad}  OFFSET {' '.join(f'{v:.6f}' for v in offs[i])}")
        rot = " ".join(f"{a}rotation" for a in order)
        pos = "Xposition Yposition Zposition " if parent is None and root_positions else ""
        lines.append(f"{pad}  CHANNELS {6 if pos else 3} {pos}{rot}")
        for k, (_, p, _) in enumerate(JOINTS):
            if p == name:
                emit(k, depth + 1)
        if name in ENDS:
            e = M @ np.array(ENDS[name]) * scale
            lines.extend(
                [
                    f"{pad}  End Site",
                    f"{pad}  {{",
                    f"{pad}    OFFSET {' '.join(f'{v:.6f}' for v in e)}",
                    f"{pad}  }}",
                ]
            )
        lines.append(f"{pad}}}")

    emit(0, 0)
    lines += ["MOTION", f"Frames: {frames}", "Frame Time: 0.033333"]
    for t in range(frames):
        vals = list(root[t]) if root_positions else []
        for j in range(len(JOINTS)):
            vals += list(angles[t, j])
        lines.append(" ".join(f"{v:.6f}" for v in vals))
    text = "\n".join(lines) + "\n"

    def axis_matrix(axis: str, deg: np.ndarray) -> np.ndarray:
        return Rotation.from_euler(axis.lower(), deg, degrees=True).as_matrix()

    ref = np.zeros((frames, len(JOINTS), 3))
    for t in range(frames):
        world_R: dict[str, np.ndarray] = {}
        world_p: dict[str, np.ndarray] = {}
        for j, (name, parent, _) in enumerate(JOINTS):
            R = np.eye(3)
            for k, a in enumerate(order):
                R = R @ axis_matrix(a, angles[t, j, k])
            if parent is None:
                world_p[name] = root[t] if root_positions else offs[0]
                world_R[name] = R
            else:
                world_p[name] = world_p[parent] + world_R[parent] @ offs[j]
                world_R[name] = world_R[parent] @ R
            ref[t, j] = world_p[name]
    unit = 0.01 if scale == 1.0 else 1.0
    ref = ref @ M * unit  # file -> glTF (M orthogonal), to metres
    assert names == [j[0] for j in JOINTS]
    return text, ref


@pytest.mark.parametrize("order", ["ZXY", "XYZ", "YZX", "ZYX", "XZY", "YXZ"])
@pytest.mark.parametrize("up", ["y", "z", "y-back"])
def test_read_matches_plain_bvh_kinematics(order: str, up: str) -> None:
    text, ref = synthetic_bvh(order, up)
    clip = read_bvh(text)
    axes = {"y": ("+Y", "+X"), "z": ("+Z", "+X"), "y-back": ("+Y", "-X")}[up]
    assert (clip.format.up, clip.format.left) == axes
    assert clip.format.unit == 0.01  # detected from the height (cm)
    assert clip.skeleton.roles["leftHand"] == "LeftHand"  # mixamo-like names without prefix
    _, pos = clip.motion.world()
    np.testing.assert_allclose(pos, ref, atol=1e-7)
    assert clip.motion.fps == 30.0
    assert clip.format.channels[0][3:] == tuple(f"{a}rotation" for a in order)


def test_tabs_crlf_and_odd_names() -> None:
    text, ref = synthetic_bvh("ZXY", "y")
    text = text.replace("JOINT Spine", "JOINT MOTION_Spine").replace(" ", "\t").replace("\n", "\r\n")
    clip = read_bvh(text)
    assert clip.skeleton.names[1] == "MOTION_Spine"
    np.testing.assert_allclose(clip.motion.world()[1], ref, atol=1e-7)


def test_metres_detected_and_given_units() -> None:
    text, ref = synthetic_bvh("ZXY", "y", scale=0.01)
    clip = read_bvh(text)
    assert clip.format.unit == 1.0
    np.testing.assert_allclose(clip.motion.world()[1], ref, atol=1e-7)
    clip_mm = read_bvh(text, units="mm")
    np.testing.assert_allclose(clip_mm.motion.world()[1], ref / 1000, atol=1e-9)


@pytest.mark.parametrize("order,up,root_pos", [("ZXY", "z", True), ("XYZ", "y", True), ("YXZ", "y", False)])
def test_round_trip_keeps_positions_and_layout(order: str, up: str, root_pos: bool) -> None:
    text, ref = synthetic_bvh(order, up, frames=11, seed=3, root_positions=root_pos)
    clip = read_bvh(text)
    out = write_bvh(clip.motion, clip.format)
    again = read_bvh(out)
    np.testing.assert_allclose(again.motion.world()[1], ref, atol=1e-4)  # 0.1 mm
    assert again.format.channels == clip.format.channels
    assert again.format.names == clip.format.names
    assert again.format.end_sites == clip.format.end_sites
    assert (again.format.up, again.format.unit) == (clip.format.up, clip.format.unit)
    lines = out.splitlines()
    assert lines[lines.index("MOTION") + 1] == "Frames: 11"


def test_default_format_writes_our_skeleton() -> None:
    skel = Skeleton.load("assets/avatar/skeleton.json")
    rng = np.random.default_rng(5)
    T = 6
    rot = Rotation.from_rotvec(rng.normal(scale=0.4, size=(T * skel.joint_count, 3))).as_quat()
    motion = Motion(skel, 60.0, rot.reshape(T, -1, 4), rng.normal(scale=0.1, size=(T, 3)), np.zeros((T, 52)))
    text = write_bvh(motion)
    back = read_bvh(text)
    assert back.format.up == "+Y" and back.format.unit == 0.01
    assert sorted(back.skeleton.names) == sorted(skel.names)  # BVH lists joints depth first
    assert back.format.profile == "mpfb-game-engine" and back.skeleton.roles == dict(skel.roles)
    order = [back.skeleton.index(n) for n in skel.names]
    np.testing.assert_allclose(back.motion.world()[1][:, order], motion.world()[1], atol=1e-4)
    assert back.motion.fps == 60.0 and back.motion.frames == T


def test_euler_helper_matches_scipy() -> None:
    a = np.random.default_rng(1).uniform(-720, 720, size=(200, 3))
    for order in ("ZXY", "XYZ", "YZX", "ZYX", "XZY", "YXZ"):
        ours = Rotation.from_quat(euler_to_quat(order, a))
        ref = Rotation.from_euler(order, a, degrees=True)
        assert np.all((ours * ref.inv()).magnitude() < 1e-9)


ONE_JOINT = "HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 3 Xrotation Yrotation Zrotation\n}\nMOTION\n"


@pytest.mark.parametrize(
    "text,fragment",
    [
        ("HIERARCHY\nROOT A\n{\nOFFSET 0 0\nCHANNELS 0\n}\nMOTION\n", "line 5: expected a number"),
        (
            ONE_JOINT.replace("Zrotation", "Wrotation") + "Frames: 1\nFrame Time: 0.1\n0 0 0\n",
            "unknown channel 'Wrotation'",
        ),
        (
            ONE_JOINT + "Frames: 2\nFrame Time: 0.1\n0 0 0\n",
            "'Frames: 2' but the MOTION section has 1 frames",
        ),
        (
            ONE_JOINT + "Frames: 1\nFrame Time: 0.1\n0 zero 0\n",
            "not a number: 'zero'",
        ),
        (
            ONE_JOINT + "Frames: 1\nFrame Time: 0.1\n0 0\n",
            "has 2 values, the HIERARCHY declares 3",
        ),
        (
            "HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 0\n}\nMOTION\nFrames: x\nFrame Time: 0.1\n",
            "frame count",
        ),
        ("just text", "is this a BVH file"),
    ],
)
def test_bad_files_give_clear_errors(text: str, fragment: str) -> None:
    with pytest.raises(BvhError, match=None) as err:
        read_bvh(text if text.startswith("HIERARCHY") else _as_file(text))
    assert fragment in str(err.value)


def _as_file(text: str):
    import tempfile
    from pathlib import Path

    f = Path(tempfile.mkdtemp()) / "bad.bvh"
    f.write_text(text)
    return f


def test_missing_file_error(tmp_path) -> None:
    with pytest.raises(BvhError, match="cannot read BVH file"):
        read_bvh(tmp_path / "nope.bvh")


def test_format_validation() -> None:
    with pytest.raises(ValueError, match="different axes"):
        BvhFormat(names=("a",), parents=(-1,), offsets=[[0, 0, 0]], channels=((),), up="+Y", left="-Y")


# -- the upstream files ---------------------------------------------------------------------------
def _upstream_files(shared_dir):
    ref = shared_dir / "reference" / "upstream"
    return sorted((ref / "dictionary").glob("*/*.bvh")) + sorted((ref / "cases").glob("*.bvh"))


def test_upstream_conventions(shared_dir) -> None:
    clip = read_bvh(shared_dir / "reference/upstream/dictionary/signs/INDEX.bvh")
    f = clip.format
    assert (f.up, f.left, f.unit, f.position_mode, f.profile) == (
        "+Z",
        "+X",
        0.01,
        "absolute",
        "upstream-avasag",
    )
    assert clip.motion.frames == 49 and clip.motion.fps == 60.0
    assert all(c[-3:] == ("Zrotation", "Xrotation", "Yrotation") for c in f.channels)
    rest_q, rest_p = clip.skeleton.rest_world()
    # rig.json: Bone_Spine2 head at z = 1.30 m (Blender) -> y = 1.30 in glTF; left clavicle at +x
    np.testing.assert_allclose(rest_p[clip.skeleton.index("Bone_Spine2")], [0.0, 1.30, 0.0], atol=1e-6)
    assert rest_p[clip.skeleton.index("Bone_L_UpperArm")][0] > 0.1
    assert clip.skeleton.roles["rightIndexProximal"] == "Bone_R_Finger11"
    assert not clip.warnings


def test_upstream_round_trip_within_a_tenth_of_a_millimetre(shared_dir) -> None:
    worst = 0.0
    for path in _upstream_files(shared_dir):
        clip = read_bvh(path)
        again = read_bvh(write_bvh(clip.motion, clip.format))
        worst = max(worst, float(np.abs(again.motion.world()[1] - clip.motion.world()[1]).max()))
        assert (
            again.format.channels == clip.format.channels and again.format.end_sites == clip.format.end_sites
        )
    assert worst < 1e-4
