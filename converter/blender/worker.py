"""Runs inside a Python that has Blender's module `bpy` (started by converter/blender/runner.py).

A standalone script (only bpy and numpy: the Python running it may be another than the project's).
It moves data between .blend/.fbx files and plain arrays; every conversion of meaning (axes, rests,
the pose-bone convention) is done by the project's own code on the arrays.

    python worker.py JOB.json      JOB = {"op": "read", "files": [...], "out": DIR}
                                         {"op": "write", "arrays": NPZ, "format": "fbx"|"blend", "out": FILE}

Prints one line `RESULT <json>`: per file either {"file", "arrays": NPZ, ...} or {"file", "error"}.
"""

from __future__ import annotations

import json
import os
import sys
import traceback

import numpy as np

try:
    import bpy
except ImportError:  # the runner checks first; this is for a Python started by hand
    print('RESULT {"fatal": "this Python has no bpy module"}')
    sys.exit(3)


class FileProblemError(Exception):
    """What is wrong with one file, said to the user (the runner adds the file name)."""


def _matrices(collection, count: int, prop: str = "matrix") -> np.ndarray:
    """(count, 4, 4) of a 4x4 matrix property of a collection (foreach_get is column-major)."""
    buf = np.zeros(count * 16, dtype=np.float64)
    collection.foreach_get(prop, buf)
    return buf.reshape(count, 4, 4).transpose(0, 2, 1)


def _armature_with_action():
    arms = [o for o in bpy.data.objects if o.type == "ARMATURE"]
    if not arms:
        raise FileProblemError("no armature in the file")
    animated = [o for o in arms if o.animation_data and o.animation_data.action]
    if not animated and len(bpy.data.actions) == 1 and len(arms) == 1:
        # one action in the file, not assigned (as saved from the action editor): it is the clip
        arms[0].animation_data_create()
        arms[0].animation_data.action = bpy.data.actions[0]
        animated = arms
    if not animated:
        names = ", ".join(repr(o.name) for o in arms)
        raise FileProblemError(f"the armature {names} has no action (no animation to import)")
    obj = animated[0]
    action = obj.animation_data.action
    if not action.fcurves:
        raise FileProblemError(f"the action {action.name!r} of armature {obj.name!r} has no keyframes")
    return obj, action, [o.name for o in animated[1:]]


def read_blend(path: str, arrays: str) -> dict:
    bpy.ops.wm.open_mainfile(filepath=path, load_ui=False)
    obj, action, others = _armature_with_action()
    scene = bpy.context.scene
    if obj.name not in scene.objects:
        scene.collection.objects.link(obj)
    bones = obj.data.bones
    names = [b.name for b in bones]
    pose_order = [obj.pose.bones.find(n) for n in names]
    parents = [names.index(b.parent.name) if b.parent else -1 for b in bones]
    start, end = (int(round(f)) for f in action.frame_range)
    frames = list(range(start, max(end, start) + 1))
    B = len(bones)
    world = np.empty((len(frames), 4, 4))
    pose = np.empty((len(frames), B, 4, 4))
    for k, f in enumerate(frames):  # Blender evaluates the action (any rotation mode, constraints)
        scene.frame_set(f)
        world[k] = np.array(obj.matrix_world)
        pose[k] = _matrices(obj.pose.bones, B)[pose_order]
    tails = np.array([b.tail_local for b in bones], float).reshape(B, 3)
    np.savez(arrays, names=np.array(names), parents=np.array(parents),
             rest=_matrices(bones, B, "matrix_local"), tails=tails, world=world, pose=pose)
    return {"arrays": arrays, "armature": obj.name, "action": action.name, "first_frame": start,
            "fps": scene.render.fps / scene.render.fps_base,
            "rotation_modes": sorted({pb.rotation_mode for pb in obj.pose.bones}), "other_armatures": others}


def write_file(arrays: str, fmt: str, out: str) -> dict:
    import mathutils

    d = np.load(arrays)
    names, parents = [str(n) for n in d["names"]], [int(p) for p in d["parents"]]
    heads, rest, lengths = d["heads"], d["rest"], d["lengths"]  # rest: (B, 4) xyzw, armature axes
    basis, root_location, fps = d["basis"], d["root_location"], float(d["fps"])
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    arm = bpy.data.armatures.new(str(d["name"]))
    obj = bpy.data.objects.new(str(d["name"]), arm)
    scene.collection.objects.link(obj)
    bpy.context.view_layer.objects.active = obj
    bpy.ops.object.mode_set(mode="EDIT")
    edit = []
    for j, name in enumerate(names):
        eb = arm.edit_bones.new(name)
        eb.head, eb.tail = (0, 0, 0), (0, float(lengths[j]), 0)
        x, y, z, w = (float(v) for v in rest[j])
        m = mathutils.Quaternion((w, x, y, z)).to_matrix().to_4x4()
        m.translation = [float(v) for v in heads[j]]
        eb.matrix = m  # head, tail and roll from the bone's rest orientation
        if parents[j] >= 0:
            eb.parent = edit[parents[j]]
        edit.append(eb)
    bpy.ops.object.mode_set(mode="OBJECT")
    order = [arm.bones.find(n) for n in names]  # Blender keeps its own bone order
    got = _matrices(arm.bones, len(names), "matrix_local")[order, :3, :3]
    want = np.array([np.array(mathutils.Quaternion((q[3], q[0], q[1], q[2])).to_matrix()) for q in rest])
    if np.abs(got - want).max() > 1e-4:
        raise FileProblemError("Blender did not keep the bones' rest orientations")
    T = len(basis)
    rate = max(1, round(fps))
    scene.render.fps, scene.render.fps_base = rate, rate / fps
    scene.frame_start, scene.frame_end = 1, T
    action = bpy.data.actions.new("mms")
    obj.animation_data_create()
    obj.animation_data.action = action
    frames = np.arange(1, T + 1, dtype=np.float64)

    def curve(path: str, index: int, values: np.ndarray, group: str) -> None:
        fc = action.fcurves.new(path, index=index, action_group=group)
        fc.keyframe_points.add(T)
        fc.keyframe_points.foreach_set("co", np.column_stack([frames, values]).reshape(-1).astype(np.float32))
        fc.keyframe_points.foreach_set("interpolation", [1] * T)  # LINEAR, as the samples were made
        fc.update()

    for j, name in enumerate(names):
        obj.pose.bones[name].rotation_mode = "QUATERNION"
        wxyz = basis[:, j][:, [3, 0, 1, 2]]
        for i in range(4):
            curve(f'pose.bones["{name}"].rotation_quaternion', i, wxyz[:, i], name)
    for i in range(3):
        curve(f'pose.bones["{names[0]}"].location', i, root_location[:, i], names[0])
    scene.frame_set(1)
    if fmt == "blend":
        bpy.ops.wm.save_as_mainfile(filepath=out, compress=True)
    else:
        bpy.ops.export_scene.fbx(filepath=out, object_types={"ARMATURE"}, add_leaf_bones=False,
                                 bake_anim=True, bake_anim_use_nla_strips=False,
                                 bake_anim_use_all_actions=False, bake_anim_force_startend_keying=True,
                                 bake_anim_simplify_factor=0.0)
    return {"file": out, "frames": T}


def main() -> int:
    job = json.loads(open(sys.argv[1], encoding="utf-8").read())
    results = []
    files = job.get("files") or [job.get("arrays")]
    for k, path in enumerate(files):
        try:
            if job["op"] == "read":
                results.append({"file": path, **read_blend(path, os.path.join(job["out"], f"clip{k}.npz"))})
            else:
                results.append(write_file(path, job["format"], job["out"]))
        except FileProblemError as e:
            results.append({"file": path, "error": str(e)})
        except RuntimeError as e:  # bpy's own errors (a file it cannot open, an operator that failed)
            results.append({"file": path, "error": str(e).strip().splitlines()[-1] if str(e).strip() else
                            "Blender could not read it"})
        except Exception as e:  # noqa: BLE001 - reported per file, with the trace for bug reports
            results.append({"file": path, "error": f"{type(e).__name__}: {e}",
                            "trace": traceback.format_exc()[-2000:]})
    print("RESULT " + json.dumps({"results": results}), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
