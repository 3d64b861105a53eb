""".blend dictionaries (upstream's layout) read through Blender: small files built here with bpy (a few
bones, keys in several rotation modes, a scaled / moved / turned armature object), imported, and
compared with Blender's own evaluation of the same files."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from converter.dictionary import load_dictionary
from converter.importers.blend import read_blend_files
from converter.rigs import pose_basis, rig_for
from tests.blender_support import blender_to_ours, bpy_exe, build_blend_files  # noqa: F401
from tests.gltf_validator import problems, validate

MODES = ["QUATERNION", "XYZ", "ZXY", "YXZ", "AXIS_ANGLE", "ZYX", "XZY", "YZX"]


def _rig(unit: float) -> list[dict]:
    """An upper body with upstream's bone names (so the upstream profile is detected), in `unit`s."""
    c = 1 / unit
    bones = [("Bone_Pelvis", None, (0, 0, .98), (0, 0, 1.06), 0.0),
             ("Bone_Spine", "Bone_Pelvis", (0, 0, 1.06), (0, 0, 1.18), 0.2),
             ("Bone_Spine1", "Bone_Spine", (0, 0, 1.18), (0, 0, 1.30), 0.0),
             ("Bone_Spine2", "Bone_Spine1", (0, 0, 1.30), (0, 0, 1.44), 1.5708),
             ("Bone_Neck", "Bone_Spine2", (0, 0, 1.44), (0, 0, 1.54), 0.0),
             ("Bone_Head", "Bone_Neck", (0, 0, 1.54), (0, 0, 1.75), 0.0)]
    for s, x in (("R", -1), ("L", 1)):
        bones += [(f"Bone_{s}_Clavicle", "Bone_Spine2", (x * .02, -.03, 1.41), (x * .17, 0, 1.43), -0.1 * x),
                  (f"Bone_{s}_UpperArm", f"Bone_{s}_Clavicle", (x * .17, 0, 1.43), (x * .46, 0, 1.43), 0.3),
                  (f"Bone_{s}_Forearm", f"Bone_{s}_UpperArm", (x * .46, 0, 1.43), (x * .72, 0, 1.43), -0.4),
                  (f"Bone_{s}_Hand", f"Bone_{s}_Forearm", (x * .72, 0, 1.43), (x * .81, 0, 1.43), 0.0),
                  (f"Bone_{s}_Finger11", f"Bone_{s}_Hand", (x * .81, -.03, 1.43), (x * .855, -.03, 1.43), .1),
                  (f"Bone_{s}_Finger12", f"Bone_{s}_Finger11", (x * .855, -.03, 1.43), (x * .88, -.03, 1.43),
                   0)]
    return [{"name": n, "parent": p, "head": [v * c for v in h], "tail": [v * c for v in t], "roll": r,
             "mode": MODES[k % len(MODES)]} for k, (n, p, h, t, r) in enumerate(bones)]


def _keys(bones: list[dict], seed: int, frames=(1, 5, 9, 13)) -> dict:
    rng = np.random.default_rng(seed)
    keys = {}
    for b in bones:
        ks = []
        for f in frames:
            e = rng.uniform(-0.6, 0.6, 3)
            if b["mode"] == "QUATERNION":
                x, y, z, w = Rotation.from_euler("xyz", e).as_quat()
                v = [w, x, y, z]
            elif b["mode"] == "AXIS_ANGLE":
                axis = rng.normal(size=3)
                v = [float(rng.uniform(-0.8, 0.8)), *(axis / np.linalg.norm(axis))]
            else:
                v = list(e)
            ks.append([f, [float(x) for x in v]])
        keys[b["name"]] = ks
    return keys


def _spec(path: Path, unit: float = 1.0, seed: int = 0, **extra) -> dict:
    bones = _rig(unit)
    root_keys = [[1, [0, 0, 0]], [7, [0.03 / unit, -0.02 / unit, 0.05 / unit]], [13, [0, 0.01 / unit, 0]]]
    return {"path": str(path), "bones": bones, "keys": _keys(bones, seed), "root_keys": root_keys,
            "scale": unit, **extra}


@pytest.fixture(scope="module")
def built(bpy_exe, tmp_path_factory):  # noqa: F811
    """Three files: upstream-like (centimetre bones, object scale 0.01), metres moved and turned, 30 fps."""
    work = tmp_path_factory.mktemp("blend")
    specs = [_spec(work / "cm.blend", unit=0.01, seed=1),
             _spec(work / "turned.blend", seed=2, location=[0.3, -0.2, 0.1], rotation_euler=[0, 0, 0.4]),
             _spec(work / "fps30.blend", seed=3, fps=30, scale=1.7)]
    return specs, build_blend_files(bpy_exe, specs, work)


def test_joint_positions_match_blenders_evaluation(built):
    specs, evaluated = built
    clips = read_blend_files([Path(s["path"]) for s in specs])
    for spec, ev, clip in zip(specs, evaluated, clips, strict=True):
        names = clip.skeleton.names
        assert clip.skeleton.roles["rightHand"] == "Bone_R_Hand"  # the upstream profile
        theirs = blender_to_ours([[frame[n] for n in names] for frame in ev["heads"]])
        _, ours = clip.motion.world()
        assert ours.shape == theirs.shape
        err = np.abs(ours - theirs).max()
        assert err <= 1e-4, f"{spec['path']}: {err * 1000:.3f} mm"
        assert np.abs(theirs - theirs[:1]).max() > 0.05  # it moves (the keys are not lost)
        assert clip.motion.fps == spec.get("fps", 60)
        assert not clip.warnings


def test_rig_rests_give_blenders_pose_bone_rotations(built):
    """The JSON's convention, against Blender itself: pose_basis == pose_bone.matrix_basis (object
    turned and scaled, bones rolled)."""
    specs, evaluated = built
    for spec, ev, clip in zip(specs, evaluated, read_blend_files([Path(s["path"]) for s in specs]),
                              strict=True):
        names = clip.rig.names
        theirs = np.array([[f[n] for n in names] for f in ev["basis"]])[..., [1, 2, 3, 0]]
        ours = pose_basis(clip.motion, clip.rig)
        err = (Rotation.from_quat(ours.reshape(-1, 4)).inv() * Rotation.from_quat(theirs.reshape(-1, 4)))
        assert np.degrees(err.magnitude()).max() < 0.01, spec["path"]


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "mms_player.cli", *args], capture_output=True, text=True,
                          timeout=600)


def test_dictionary_import_of_upstreams_layout_plays(bpy_exe, tmp_path):  # noqa: F811
    """<class>/trimmed/<GLOSS>.blend and flat files -> our dictionary (with the rig) -> an MMS plays."""
    root = tmp_path / "blend-dict"
    for rel in ("signs/trimmed", "fa/trimmed"):
        (root / rel).mkdir(parents=True)
    specs = [_spec(root / "signs" / "trimmed" / "INDEX.blend", unit=0.01, seed=4),
             _spec(root / "fa" / "trimmed" / "A.blend", unit=0.01, seed=5),
             _spec(root / "HAUS.blend", unit=0.01, seed=6)]
    build_blend_files(bpy_exe, specs, tmp_path)
    out = tmp_path / "imported"
    res = _cli("dictionary", "import", str(root), "-o", str(out))
    assert res.returncode == 0, res.stderr
    d = load_dictionary(out)
    assert sorted(str(g) for g in d.glosses()) == ["HAUS", "INDEX", "fa:A"]
    rig = rig_for(d.skeleton, d.meta.get("rig"))
    assert rig is not None and rig.names[0] == "Bone_Pelvis"  # the file's own bones and rests
    mms = tmp_path / "s.mms.csv"
    mms.write_text("maingloss,duration,transition\nINDEX,0.3,0.1\nfa:A,0.3,0.1\nHAUS,0.3,0.1\n")
    glb, js = tmp_path / "s.glb", tmp_path / "s.json"
    for target in (glb, js):
        res = _cli("realize", str(mms), "-o", str(target), "--dictionary", str(out))
        assert res.returncode == 0, res.stderr
    assert problems(validate(glb)) == []
    doc = json.loads(js.read_text())
    assert doc["bones"] == list(rig.names)


def test_blend_without_armature_or_action_is_a_clear_error(bpy_exe, tmp_path):  # noqa: F811
    bad = tmp_path / "bad"
    bad.mkdir()
    no_arm = bad / "NOARM.blend"
    build_blend_files(bpy_exe, [{"path": str(no_arm), "armature": False}], tmp_path)
    res = _cli("dictionary", "import", str(bad), "-o", str(tmp_path / "o1"))
    assert res.returncode == 2 and str(no_arm) in res.stderr and "no armature" in res.stderr, res.stderr
    assert "Traceback" not in res.stderr
    no_arm.unlink()
    no_action = bad / "STILL.blend"
    build_blend_files(bpy_exe, [{**_spec(no_action), "action": False}], tmp_path)
    res = _cli("dictionary", "import", str(bad), "-o", str(tmp_path / "o2"))
    assert res.returncode == 2 and str(no_action) in res.stderr and "no action" in res.stderr, res.stderr


def test_without_bpy_the_error_names_the_extra(tmp_path, monkeypatch):
    """Runs everywhere: a Python without bpy (or none) gives the install hint, not a stack trace."""
    (tmp_path / "src").mkdir()
    (tmp_path / "src" / "X.blend").write_bytes(b"BLENDER-v402 not really")
    for exe in ("/nonexistent/python", _python_without_bpy()):
        if exe is None:
            continue
        res = subprocess.run([sys.executable, "-m", "mms_player.cli", "dictionary", "import",
                              str(tmp_path / "src"), "-o", str(tmp_path / "out")],
                             capture_output=True, text=True, timeout=120, env=_env(MMS_BPY_PYTHON=exe))
        assert res.returncode == 2, res.stderr
        assert "mms-player[blender]" in res.stderr and "Traceback" not in res.stderr, res.stderr


def _python_without_bpy() -> str | None:
    import shutil

    for name in ("python3", "python3.12", "python3.11"):
        exe = shutil.which(name)
        if exe and subprocess.run([exe, "-c", "import bpy"], capture_output=True).returncode != 0:
            return exe
    return None


def _env(**extra: str) -> dict:
    import os

    return {**os.environ, **extra}
