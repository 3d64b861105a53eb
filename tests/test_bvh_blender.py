"""Our BVH files imported by Blender's own BVH importer (bpy) give our FK joint positions (0.1 mm).

bpy comes with the optional extra `[blender]` (a 520 MB wheel, CPython 3.11; `make setup` installs
it), or from a Python named by MMS_BPY_PYTHON (converter/blender/runner.py). Skipped otherwise.
"""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

from converter.bvh import read_bvh, write_bvh
from converter.skeleton import Skeleton
from tests.blender_support import bpy_exe  # noqa: F401  (fixture)
from tests.test_bvh_browser import ours_in_file_units, random_motion
from tests.test_bvh_io import synthetic_bvh

# Runs inside Blender's Python: import each file with no axis change and unit scale, report bone heads.
BLENDER_SCRIPT = """
import json, sys
import bpy
out = []
for path, frame in json.loads(sys.argv[1]):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_anim.bvh(filepath=path, axis_forward="Y", axis_up="Z", global_scale=1.0, frame_start=1,
                            rotate_mode="NATIVE", use_fps_scale=False)
    obj = bpy.context.object
    bpy.context.scene.frame_set(frame + 1)
    out.append({pb.name: list(obj.matrix_world @ pb.head) for pb in obj.pose.bones})
print("JSON" + json.dumps(out))
"""


@pytest.fixture(scope="module")
def bpy_python(bpy_exe: str) -> str:  # noqa: F811
    return bpy_exe


def blender_positions(exe: str, jobs: list[tuple[Path, int]]) -> list[dict]:
    arg = json.dumps([[str(p), k] for p, k in jobs])
    res = subprocess.run([exe, "-c", BLENDER_SCRIPT, arg], capture_output=True, text=True, timeout=300)
    line = next((x for x in res.stdout.splitlines() if x.startswith("JSON")), None)
    assert line is not None, res.stderr[-2000:]
    return json.loads(line[4:])


def test_blender_import_matches_our_fk(bpy_python: str, tmp_path: Path) -> None:
    cases = []
    m = random_motion(Skeleton.load("assets/avatar/skeleton.json"))
    cases.append(("avatar", m, write_bvh(m), 3))
    clip = read_bvh(synthetic_bvh("XYZ", "z", frames=6, seed=2)[0])  # Z up, absolute root channels
    cases.append(("synthetic", clip.motion, write_bvh(clip.motion, clip.format), 4))
    shared = Path(__file__).resolve().parents[2] / "shared" / "reference" / "upstream" / "dictionary"
    if (shared / "signs" / "HAUS.bvh").is_file():  # the upstream rig: position channels below the root
        up = read_bvh(shared / "signs" / "HAUS.bvh")
        cases.append(("upstream", up.motion, write_bvh(up.motion, up.format), 40))
    jobs = []
    for name, _, text, frame in cases:
        (tmp_path / f"{name}.bvh").write_text(text)
        jobs.append((tmp_path / f"{name}.bvh", frame))
    got = blender_positions(bpy_python, jobs)
    for (name, motion, text, frame), heads in zip(cases, got, strict=True):
        fmt = read_bvh(text).format
        ours = ours_in_file_units(motion, fmt, frame)
        theirs = np.array([heads[n] for n in fmt.names])
        assert np.abs(theirs - ours).max() * fmt.unit < 1e-4, name
