"""The `.pose` importer: our reader against pose-format's, the solver on landmarks of known poses, bad
files refused with their name and nothing written, and the CLI."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from converter.avatar import load_avatar_skeleton
from converter.dictionary import load_dictionary
from converter.pose import PoseFormatError, PoseSolveError, read_pose, solve_pose
from converter.pose.fidelity import clip_fidelity, segment_reference
from converter.pose.format import parse_pose
from converter.pose.hand import HandModel, fit_hand, project
from mms_player.cli import main
from tests.pose_files import known_hand_motion, synthetic_pose, to_pixels


@pytest.fixture(scope="module")
def skeleton():
    return load_avatar_skeleton()


def _write(tmp_path: Path, name: str, data: bytes) -> Path:
    p = tmp_path / name
    p.write_bytes(data)
    return p


def test_reader_matches_pose_format(tmp_path: Path) -> None:
    from pose_format import Pose

    data = synthetic_pose(12, depth=True)
    theirs = Pose.read(data)
    ours = parse_pose(data, "x.pose")
    assert ours.fps == theirs.body.fps and ours.frames == theirs.body.data.shape[0]
    assert [c.name for c in theirs.header.components] == list(ours.components)
    got = np.concatenate([c.data for c in ours.components.values()], axis=1)
    conf = np.concatenate([c.confidence for c in ours.components.values()], axis=1)
    assert np.array_equal(got, np.asarray(theirs.body.data.data[:, 0], dtype=np.float64))
    assert np.array_equal(conf, np.asarray(theirs.body.confidence[:, 0], dtype=np.float64))
    assert ours.components["RIGHT_HAND_LANDMARKS"].points[4] == "THUMB_TIP"


def test_reader_matches_pose_format_on_a_recorded_letter(spoken_to_signed_wheel) -> None:
    from pose_format import Pose

    member = next(n for n in spoken_to_signed_wheel.namelist() if n.endswith(".pose") and "/gsg/" in n)
    data = spoken_to_signed_wheel.read(member)
    theirs, ours = Pose.read(data), parse_pose(data, member)
    got = np.concatenate([c.data for c in ours.components.values()], axis=1)
    assert np.array_equal(got, np.asarray(theirs.body.data.data[:, 0], dtype=np.float64))
    assert len(ours.components["FACE_LANDMARKS"].points) == 478


@pytest.mark.parametrize("cut", [5, 40, 400, -7])
def test_truncated_file_is_an_error_naming_it(tmp_path: Path, cut: int) -> None:
    data = synthetic_pose(6)
    path = _write(tmp_path, "cut.pose", data[:cut])
    with pytest.raises(PoseFormatError, match="cut.pose") as exc:
        read_pose(path)
    assert "truncated" in str(exc.value) or "bytes" in str(exc.value) or "version" in str(exc.value)


def test_not_a_pose_file_is_an_error_naming_it(tmp_path: Path) -> None:
    path = _write(tmp_path, "letter.pose", b"maingloss,duration\nINDEX,1\n" * 20)
    with pytest.raises(PoseFormatError, match=r"letter\.pose.*not a readable \.pose file"):
        read_pose(path)
    with pytest.raises(PoseFormatError, match="no such file"):
        read_pose(tmp_path / "missing.pose")


def test_no_hand_component_and_hand_never_tracked(tmp_path: Path, skeleton) -> None:
    no_hand = parse_pose(synthetic_pose(8, hand=False), "nohand.pose")
    with pytest.raises(PoseSolveError, match=r"nohand\.pose: no hand components"):
        solve_pose(no_hand, skeleton)
    lost = parse_pose(synthetic_pose(8, tracked=False), "lost.pose")
    with pytest.raises(PoseSolveError, match=r"lost\.pose: the signing hand .* never tracked"):
        solve_pose(lost, skeleton)


def test_hand_fit_recovers_known_poses_from_2d(skeleton) -> None:
    """Landmarks made by the avatar's own hand model (so proportions agree): the fit reprojects them
    to within 1 % of the hand size, and recovers the 3D finger positions (not only their 2D)."""
    model = HandModel.from_skeleton(skeleton, "right")
    params, G = known_hand_motion(16, seed=3)
    pts3 = model.points(params, G)
    target = to_pixels(pts3)[..., :2]
    fit = fit_hand(model, target)
    got3 = model.points(fit.params, fit.orientation)
    got2 = project(got3) * fit.scale[:, None, None]
    got2 += (target - got2).mean(1, keepdims=True)
    size = np.linalg.norm(target[:, 9] - target[:, 0], axis=-1)
    assert np.median(np.linalg.norm(got2 - target, axis=-1).mean(1) / size) < 0.01
    err3 = np.linalg.norm((got3 - got3[:, :1]) - (pts3 - pts3[:, :1]), axis=-1).mean(1)
    assert np.median(err3) < 0.01  # metres: depth recovered, no mirror-image hand
    assert np.all(fit.params >= model.lower - 1e-9) and np.all(fit.params <= model.upper + 1e-9)


def test_hand_fit_uses_depth_where_the_file_has_it(skeleton) -> None:
    model = HandModel.from_skeleton(skeleton, "right")
    params, G = known_hand_motion(10, seed=5)
    pts = to_pixels(model.points(params, G))
    fit = fit_hand(model, pts[..., :2], depth=pts[..., 2])
    err3 = np.linalg.norm(model.points(fit.params, fit.orientation) - model.points(params, G), axis=-1)
    assert np.median(err3) < 0.006


def test_solved_clip_follows_the_landmarks(skeleton) -> None:
    pose = parse_pose(synthetic_pose(20), "known.pose")
    motion = solve_pose(pose, skeleton)
    assert motion.fps == 60.0 and motion.frames == 39 and np.isfinite(motion.rotations).all()
    f = clip_fidelity(motion, pose, segment_reference([pose]))
    assert np.median(f.hand_error) < 0.03
    assert np.median(f.direction_error) < 4.0
    assert np.median(f.wrist_error) < 0.05


def test_lost_frames_are_filled_from_neighbours(skeleton) -> None:
    data = bytearray(synthetic_pose(20))
    pose = parse_pose(bytes(data), "gaps.pose")
    hand = pose.components["RIGHT_HAND_LANDMARKS"]
    hand.confidence[6:9] = 0.0  # lost for three frames
    hand.data[6:9] = 0.0  # as MediaPipe writes a lost hand
    motion = solve_pose(pose, skeleton)
    assert np.isfinite(motion.rotations).all()
    j = skeleton.role_index("rightIndexProximal")
    q = motion.rotations[:, j]
    step = 2 * np.degrees(np.arccos(np.clip(np.abs(np.sum(q[1:] * q[:-1], axis=1)), 0, 1)))
    assert step.max() < 15.0  # no snap to rest and back


def test_import_pose_cli_writes_a_recorded_dictionary(capsys, tmp_path: Path) -> None:
    src = tmp_path / "rec"
    src.mkdir()
    _write(src, "hello.pose", synthetic_pose(12, seed=1))
    _write(src, "wave.pose", synthetic_pose(12, seed=2))
    index = src / "index.csv"
    index.write_text("path,glosses\nrec/hello.pose,HALLO\nwave.pose,num:5\n", encoding="utf-8")
    out = tmp_path / "out"
    code = main(["dictionary", "import-pose", str(src), "-o", str(out), "--index", str(index),
                 "--licence", "CC-BY-4.0"])
    assert code == 0, capsys.readouterr().err
    d = load_dictionary(out)
    assert {str(g) for g in d.glosses()} == {"HALLO", "num:5"}
    e = d.entry(next(iter(d.glosses())))
    assert e.recorded and e.licence == "CC-BY-4.0" and e.source.file.endswith(".pose")
    data = json.loads((out / "index.json").read_text(encoding="utf-8"))
    assert data["synthetic"] is False and all(x["recorded"] for x in data["entries"])


def test_import_pose_cli_bad_file_writes_nothing(capsys, tmp_path: Path) -> None:
    src = tmp_path / "rec"
    src.mkdir()
    _write(src, "good.pose", synthetic_pose(8))
    _write(src, "bad.pose", synthetic_pose(8)[:300])
    out = tmp_path / "out"
    code = main(["dictionary", "import-pose", str(src), "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and "bad.pose" in err and "Traceback" not in err
    assert not out.exists()
    _write(src, "bad.pose", synthetic_pose(8, tracked=False))
    code = main(["dictionary", "import-pose", str(src), "-o", str(out), "--signer-hand", "right"])
    err = capsys.readouterr().err
    assert code == 2 and "bad.pose" in err and "never tracked" in err and not out.exists()


def test_left_handed_recording_is_mirrored_onto_the_right_hand(skeleton) -> None:
    from converter.pose import SolveOptions

    pose = parse_pose(synthetic_pose(10), "left.pose")
    comps = pose.components
    # make it a left-handed recording: mirror x and move the hand to the left component
    right, left = comps["RIGHT_HAND_LANDMARKS"], comps["LEFT_HAND_LANDMARKS"]
    left.data[:] = right.data * [-1.0, 1.0, 1.0]
    left.confidence[:] = right.confidence
    right.confidence[:] = 0.0
    body = comps["POSE_LANDMARKS"]
    body.data[..., 0] *= -1.0
    body.data[:, [11, 12, 13, 14, 15, 16]] = body.data[:, [12, 11, 14, 13, 16, 15]]
    body.confidence[:, [11, 12, 13, 14, 15, 16]] = body.confidence[:, [12, 11, 14, 13, 16, 15]]
    mirrored = solve_pose(pose, skeleton, options=SolveOptions(signer_hand="left"))
    direct = solve_pose(parse_pose(synthetic_pose(10), "right.pose"), skeleton)
    j = skeleton.role_index("rightIndexIntermediate")
    assert np.abs(np.abs(np.sum(mirrored.rotations[:, j] * direct.rotations[:, j], -1)) - 1).max() < 1e-3
    auto = solve_pose(pose, skeleton, options=SolveOptions(signer_hand="auto"))  # the hand it tracks
    assert np.array_equal(auto.rotations, mirrored.rotations)
    with pytest.raises(PoseSolveError, match="never tracked"):
        solve_pose(pose, skeleton)  # read as right-handed, its right hand is lost


def test_rotation_rate_limit_bounds_steps_and_keeps_slow_turns() -> None:
    """The hand's rotation filter: a turn slower than the bound passes unchanged; a jump (a fit that
    spins on a blurred frame) is spread over frames, none turning faster than the bound."""
    from scipy.spatial.transform import Rotation

    from converter.pose.filter import rate_limit_rotation

    fps, bound = 30.0, 10.0
    t = np.arange(40) / fps
    slow = Rotation.from_rotvec(np.outer(2.0 * t, [0.0, 0.0, 1.0])).as_quat()  # 2 rad/s
    same = np.abs(np.sum(rate_limit_rotation(slow, fps, bound) * slow, axis=-1))
    np.testing.assert_allclose(same, 1.0, atol=1e-9)
    jump = slow.copy()
    jump[10:] = Rotation.from_rotvec([0.0, 2.5, 0.0]).as_quat()  # 2.5 rad in one frame
    out = rate_limit_rotation(jump, fps, bound)
    step = 2 * np.arccos(np.clip(np.abs(np.sum(out[1:] * out[:-1], axis=-1)), 0.0, 1.0))
    assert step.max() <= 1.01 * bound / fps
    np.testing.assert_allclose(np.abs(np.sum(out[[0, -1]] * jump[[0, -1]], axis=-1)), 1.0, atol=1e-9)
