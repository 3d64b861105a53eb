"""Round trips through Blender's own importers: BVH -> ours -> GLB -> Blender's glTF importer, and
-> FBX -> Blender's FBX importer (and -> .blend -> our .blend import): joint positions within 1 mm."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from converter.avatar import avatar_path, load_avatar_skeleton
from converter.bvh import read_bvh
from converter.importers.blend import read_blend_files
from converter.motion import Motion
from converter.rigs import pose_basis, rig_for
from converter.writers import write_motion
from converter.writers.blender_files import rig_from_skeleton, write_blender_file
from converter.writers.glb import on_avatar
from tests.blender_support import blender_import, blender_to_ours, bpy_exe  # noqa: F401
from tests.gltf_validator import problems, validate
from tests.test_bvh_io import synthetic_bvh

ROOT = Path(__file__).resolve().parents[1]
HAUS = ROOT.parent / "shared" / "reference" / "upstream" / "dictionary" / "signs" / "HAUS.bvh"


def _sources() -> list[tuple[str, Motion, object]]:
    """(name, motion, rig for FBX): a synthetic Z-up BVH on its own bones; upstream's rig when shared."""
    out = []
    syn = read_bvh(synthetic_bvh("XYZ", "z", frames=6, seed=2)[0])
    out.append(("synthetic", syn.motion, None))
    if HAUS.is_file():
        up = read_bvh(HAUS)
        out.append(("upstream", up.motion, rig_for(up.skeleton)))
    return out


def _max_error(motion: Motion, imported: dict, first: int) -> tuple[float, int]:
    """Largest distance between our FK joints and Blender's heads (frames aligned from `first`)."""
    _, p = motion.world()
    frames = imported["frames"]
    names = [n for n in motion.skeleton.names if n in frames[0]]
    theirs = blender_to_ours(np.array([[f[n] for n in names] for f in frames]))
    ours = p[:, [motion.skeleton.index(n) for n in names]]
    assert len(theirs) == motion.frames, (len(theirs), motion.frames)
    return float(np.abs(theirs - ours).max()), len(names)


def test_fbx_round_trip_through_blenders_fbx_importer(bpy_exe, tmp_path):  # noqa: F811
    files, motions = [], []
    for name, motion, rig in _sources():
        files.append(write_blender_file(motion, tmp_path / f"{name}.fbx", rig))
        motions.append(motion)
    imports = blender_import(bpy_exe, [(f, m.fps) for f, m in zip(files, motions, strict=True)])
    for f, motion, imported in zip(files, motions, imports, strict=True):
        assert imported["fps"] == motion.fps
        err, count = _max_error(motion, imported, imported["start"])
        assert count == motion.skeleton.joint_count, f.name  # every bone, by its name
        assert err <= 1e-3, f"{f.name}: {err * 1000:.3f} mm"


def test_glb_round_trip_through_blenders_gltf_importer(bpy_exe, tmp_path):  # noqa: F811
    avatar = load_avatar_skeleton()
    files, motions = [], []
    for name, motion, _ in _sources():
        for embed in (None, avatar_path()):
            f = tmp_path / f"{name}{'-avatar' if embed else ''}.glb"
            f.write_bytes(write_motion(motion, "glb", embed_avatar=embed))
            assert problems(validate(f)) == [], f.name
            files.append(f)
            motions.append(on_avatar(motion, avatar))  # what the GLB holds: the motion on the avatar
    imports = blender_import(bpy_exe, [(f, m.fps) for f, m in zip(files, motions, strict=True)])
    for f, motion, imported in zip(files, motions, imports, strict=True):
        err, count = _max_error(motion, imported, imported["start"])
        assert count == avatar.joint_count, f.name
        assert err <= 1e-3, f"{f.name}: {err * 1000:.3f} mm"


def test_blend_export_reads_back_with_its_rig(bpy_exe, tmp_path):  # noqa: F811
    """-> .blend -> our .blend import: the same joints and, on upstream's rig, the same pose-bone keys."""
    for name, motion, rig in _sources():
        path = write_blender_file(motion, tmp_path / f"{name}.blend", rig)
        (clip,) = read_blend_files([path])
        _, ours = motion.world()
        _, back = clip.motion.world()
        idx = [clip.skeleton.index(n) for n in motion.skeleton.names]
        assert np.abs(back[:, idx] - ours).max() <= 1e-4, name
        used = rig or rig_from_skeleton(motion.skeleton)
        np.testing.assert_allclose(np.abs(np.sum(pose_basis(clip.motion, clip.rig) * pose_basis(motion, used),
                                                 axis=-1)), 1.0, atol=1e-6)


def test_realize_writes_fbx_and_blend(bpy_exe, tmp_path):  # noqa: F811
    mms = tmp_path / "s.mms.csv"
    mms.write_text("maingloss,duration,transition\nINDEX,0.5,0.2\nNICHT,0.5,0.2\n")
    for suffix in (".fbx", ".blend"):
        out = tmp_path / f"s{suffix}"
        res = subprocess.run([sys.executable, "-m", "mms_player.cli", "realize", str(mms), "-o", str(out)],
                             capture_output=True, text=True, timeout=600)
        assert res.returncode == 0, res.stderr
        assert out.stat().st_size > 10_000


def test_realize_fbx_without_bpy_names_the_extra(tmp_path):
    mms = tmp_path / "s.mms.csv"
    mms.write_text("maingloss,duration\nINDEX,0.5\n")
    import os

    res = subprocess.run([sys.executable, "-m", "mms_player.cli", "realize", str(mms), "-o",
                          str(tmp_path / "s.fbx")], capture_output=True, text=True, timeout=300,
                         env={**os.environ, "MMS_BPY_PYTHON": "/nonexistent/python"})
    assert res.returncode == 2 and "mms-player[blender]" in res.stderr and "Traceback" not in res.stderr


@pytest.mark.parametrize("suffix", [".fbx", ".blend"])
def test_unknown_blender_suffix_is_refused(suffix, tmp_path):
    m = Motion.rest(load_avatar_skeleton(), 2)
    with pytest.raises(ValueError, match="Blender writes"):
        write_blender_file(m, tmp_path / f"x{suffix}.txt")
