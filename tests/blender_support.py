"""Blender (bpy) in tests: build small .blend files, and read files back with Blender's own importers.

Both run in the Python that converter/blender/runner.py would use (this environment when the
`[blender]` extra is installed, or MMS_BPY_PYTHON); tests skip with the runner's reason otherwise.
"""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

from converter.blender import BlenderMissingError, blender_python

# Each spec: {"path", "bones": [{name, parent, head, tail, roll, mode}], "scale", "location",
# "rotation_euler", "fps", "keys": {bone: [[frame, [values]]...]}, "root_keys": [[frame, [x, y, z]]],
# "action": bool, "armature": bool}. Prints per file Blender's evaluated world heads per frame and
# each pose bone's basis rotation (matrix_basis) as wxyz.
BUILD = r"""
import json, sys
import bpy, mathutils
out = []
for spec in json.loads(open(sys.argv[1]).read()):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.fps = spec.get("fps", 60)
    if not spec.get("armature", True):
        bpy.ops.mesh.primitive_cube_add()
        bpy.ops.wm.save_as_mainfile(filepath=spec["path"])
        out.append({})
        continue
    arm = bpy.data.armatures.new("Armature")
    obj = bpy.data.objects.new("Rig", arm)
    scene.collection.objects.link(obj)
    bpy.context.view_layer.objects.active = obj
    obj.location = spec.get("location", (0, 0, 0))
    obj.rotation_euler = spec.get("rotation_euler", (0, 0, 0))
    obj.scale = [spec.get("scale", 1.0)] * 3
    bpy.ops.object.mode_set(mode="EDIT")
    eb = {}
    for b in spec["bones"]:
        e = arm.edit_bones.new(b["name"])
        e.head, e.tail, e.roll = b["head"], b["tail"], b.get("roll", 0.0)
        if b.get("parent"):
            e.parent = eb[b["parent"]]
            e.use_connect = b.get("connect", False)
        eb[b["name"]] = e
    bpy.ops.object.mode_set(mode="OBJECT")
    for b in spec["bones"]:
        pb = obj.pose.bones[b["name"]]
        pb.rotation_mode = b.get("mode", "QUATERNION")
        for f, v in spec["keys"].get(b["name"], []):
            if pb.rotation_mode == "QUATERNION":
                pb.rotation_quaternion = v
                pb.keyframe_insert("rotation_quaternion", frame=f)
            elif pb.rotation_mode == "AXIS_ANGLE":
                pb.rotation_axis_angle = v
                pb.keyframe_insert("rotation_axis_angle", frame=f)
            else:
                pb.rotation_euler = v
                pb.keyframe_insert("rotation_euler", frame=f)
    root = obj.pose.bones[spec["bones"][0]["name"]]
    for f, v in spec.get("root_keys", []):
        root.location = v
        root.keyframe_insert("location", frame=f)
    if not spec.get("action", True):
        obj.animation_data_clear()
        for a in list(bpy.data.actions):
            bpy.data.actions.remove(a)
    heads, basis = [], []
    if spec.get("action", True):
        start, end = (int(round(x)) for x in obj.animation_data.action.frame_range)
        for f in range(start, end + 1):
            scene.frame_set(f)
            heads.append({pb.name: list(obj.matrix_world @ pb.head) for pb in obj.pose.bones})
            basis.append({pb.name: list(pb.matrix_basis.to_quaternion()) for pb in obj.pose.bones})
    bpy.ops.wm.save_as_mainfile(filepath=spec["path"])
    out.append({"heads": heads, "basis": basis})
print("JSON" + json.dumps(out))
"""

# Blender's own importers: world heads of every bone (armatures) or object (empties) per frame.
IMPORT = r"""
import json, sys
import bpy
out = []
for path, fps in json.loads(sys.argv[1]):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.context.scene.render.fps = fps  # the importers place keys at time * the scene's rate
    if path.endswith(".fbx"):
        bpy.ops.import_scene.fbx(filepath=path)
    else:
        bpy.ops.import_scene.gltf(filepath=path)
    scene = bpy.context.scene
    objs = list(scene.objects)
    actions = [o.animation_data.action for o in objs if o.animation_data and o.animation_data.action]
    start = min(int(round(a.frame_range[0])) for a in actions)
    end = max(int(round(a.frame_range[1])) for a in actions)
    frames = []
    for f in range(start, end + 1):
        scene.frame_set(f)
        heads = {}
        for o in objs:
            if o.type == "ARMATURE":
                heads.update({pb.name: list(o.matrix_world @ pb.head) for pb in o.pose.bones})
            elif o.type == "EMPTY":
                heads.setdefault(o.name, list(o.matrix_world.translation))
        frames.append(heads)
    out.append({"start": start, "fps": scene.render.fps / scene.render.fps_base, "frames": frames})
print("JSON" + json.dumps(out))
"""


@pytest.fixture(scope="session")
def bpy_exe() -> str:
    try:
        return blender_python()
    except BlenderMissingError as e:
        pytest.skip(f"Blender's bpy is not available: {e}")


def _run(exe: str, script: str, arg: str) -> list:
    res = subprocess.run([exe, "-c", script, arg], capture_output=True, text=True, timeout=600)
    line = next((x for x in res.stdout.splitlines() if x.startswith("JSON")), None)
    assert line is not None, (res.stdout[-2000:], res.stderr[-3000:])
    return json.loads(line[4:])


def build_blend_files(exe: str, specs: list[dict], work: Path) -> list[dict]:
    spec_file = work / "specs.json"
    spec_file.write_text(json.dumps(specs))
    return _run(exe, BUILD, str(spec_file))


def blender_import(exe: str, files: list[tuple[Path, float]]) -> list[dict]:
    """Per (file, its frame rate): {"start": first frame, "fps", "frames": [{name: world head}, ...]}."""
    return _run(exe, IMPORT, json.dumps([[str(p), round(fps)] for p, fps in files]))


def blender_to_ours(points: np.ndarray) -> np.ndarray:
    """Blender world (Z up, facing -Y, left +X) -> ours (Y up, facing +Z, left +X)."""
    from converter.bvh.format import axis_matrix

    return np.asarray(points) @ axis_matrix("+Z", "+X").T
