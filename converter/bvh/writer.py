"""Write a Motion as BVH text, on a given rig layout (BvhFormat) or a plain one for its skeleton.

Frame k of the file is frame k of the motion, at time k / fps (frame 0 at time 0). Rotations convert
from our world by C^-1 R C (C: file -> glTF axes), Euler angles are unwrapped over time so that
consecutive frames do not jump by 360 degrees.
"""

from __future__ import annotations

import io

import numpy as np
from scipy.spatial.transform import Rotation

from ..motion import Motion
from .format import BvhFormat, rotation_groups


def write_bvh(motion: Motion, fmt: BvhFormat | None = None) -> str:
    """BVH text of `motion`. With `fmt` (e.g. a BVH dictionary's `meta["bvh_format"]`) the file keeps that
    rig's names, offsets, axes, units, channel orders and end sites; a motion on another skeleton is
    retargeted onto that rig first. Without it: Y up, centimetres, ZXY, the motion's own joints."""
    if fmt is None:
        fmt = BvhFormat.for_skeleton(motion.skeleton)
    if set(motion.skeleton.names) != set(fmt.names):
        from ..retarget import retarget  # only needed across rigs

        motion = retarget(motion, fmt.skeleton())
    data = _frame_matrix(motion, fmt)
    out = io.StringIO()
    out.write("HIERARCHY\n")
    _write_hierarchy(out, fmt)
    out.write(f"MOTION\nFrames: {motion.frames}\nFrame Time: {1.0 / motion.fps:.6f}\n")
    np.savetxt(out, data, fmt="%.6f", delimiter=" ")
    return out.getvalue()


def _write_hierarchy(out: io.StringIO, fmt: BvhFormat) -> None:
    children: dict[int, list[int]] = {j: [] for j in range(fmt.joint_count)}
    for j, p in enumerate(fmt.parents):
        if p >= 0:
            children[p].append(j)
    ends: dict[int, list[tuple[float, float, float]]] = {}
    for j, off in fmt.end_sites:
        ends.setdefault(j, []).append(off)

    def joint(j: int, depth: int) -> None:
        pad = "\t" * depth
        out.write(f"{pad}{'ROOT' if depth == 0 else 'JOINT'} {fmt.names[j]}\n{pad}{{\n")
        out.write(f"{pad}\tOFFSET {_xyz(fmt.offsets[j])}\n")
        out.write(
            f"{pad}\tCHANNELS {len(fmt.channels[j])} {' '.join(fmt.channels[j])}\n".replace(" \n", "\n")
        )
        for c in children[j]:
            joint(c, depth + 1)
        for off in ends.get(j, ()):
            out.write(f"{pad}\tEnd Site\n{pad}\t{{\n{pad}\t\tOFFSET {_xyz(off)}\n{pad}\t}}\n")
        out.write(f"{pad}}}\n")

    joint(0, 0)


def _xyz(v) -> str:
    return " ".join(f"{float(x):.6f}" for x in v)


def _frame_matrix(motion: Motion, fmt: BvhFormat) -> np.ndarray:
    """(T, channels) values in file units, axes and channel order."""
    T = motion.frames
    C = fmt.axis_matrix
    perm = [motion.skeleton.index(n) for n in fmt.names]  # file order (depth first) from ours
    rotations = motion.rotations[:, perm]
    starts = np.cumsum([0] + [len(c) for c in fmt.channels])
    data = np.zeros((T, int(starts[-1])))
    groups = rotation_groups(fmt.channels, starts)
    for order, (joints, cols) in groups.items():
        full = order + "".join(a for a in "XYZ" if a not in order)  # fewer than 3 axes: drop the rest
        q = rotations[:, joints].reshape(-1, 4).copy()
        q[:, :3] = q[:, :3] @ C  # C^-1 R C: the same angle about the axis C^T a (C is a rotation)
        ang = Rotation.from_quat(q).as_euler(full, degrees=True).reshape(T, len(joints), 3)
        ang = np.unwrap(ang, period=360.0, axis=0)[..., : len(order)]
        data[:, np.array(cols)] = ang
    root_file = motion.root_translation @ C / fmt.unit  # C orthogonal: file = C^T @ gltf
    for j, chans in enumerate(fmt.channels):
        for k, c in enumerate(chans):
            if c.endswith("position"):
                a = "XYZ".index(c[0])
                value = root_file[:, a] if j == 0 else np.full(T, fmt.offsets[j, a])
                data[:, starts[j] + k] = (
                    value if fmt.position_mode == "absolute" else value - fmt.offsets[j, a]
                )
    return data
