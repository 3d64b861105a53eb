"""Upstream's animation JSON: per frame and bone, the bone's rotation as upstream's exporter writes it.

Upstream answers `POST /api/mms/animation` with Blender's pose-bone rotations: each bone's rotation
relative to its rest, in the bone's own axes (`basis = R^-1 * B * R`, converter/rigs/rig.py), for the
bones of its rig in the rig's order. So the JSON is written on a rig whose rest axes are known: the
dictionary's own (a rig file, a .blend import) when the motion is on it, else upstream's reference rig
(`converter/rigs/profiles/upstream-avasag.rig.json`), onto which other rigs' motion is retargeted.
"""

from __future__ import annotations

import numpy as np

from ..motion import Motion
from ..rigs import Rig, pose_basis, rig_for, upstream_rig


def json_rig(motion: Motion, rig: Rig | None = None) -> tuple[Rig, Motion]:
    """The rig the JSON is on and the motion on a skeleton holding its bones (retargeted if needed)."""
    rig = rig if rig is not None and rig.fits(motion.skeleton) else rig_for(motion.skeleton) or rig
    rig = rig or upstream_rig()
    if rig.fits(motion.skeleton):
        return rig, motion
    from ..retarget import retarget  # another rig: bring the motion onto the JSON's rig

    return rig, retarget(motion, rig.skeleton())


def write_upstream_json(motion: Motion, rig: Rig | None = None) -> dict:
    """{"bones": [...], "samplingRate": "1/fps", "animData": [{"rotationsDatas": [{"boneRotation":
    [w, x, y, z]}, ...one per bone]}, ...one per frame]}; quaternions as strings, like upstream.
    `rig`: the dictionary's rig when it has one (see the module docstring)."""
    rig, motion = json_rig(motion, rig)
    q = pose_basis(motion, rig)
    q = np.where(q[..., 3:4] < 0, -q, q)  # one sign per rotation, w >= 0, as to_quaternion() gives
    text = np.char.mod("%.7g", np.round(q[..., [3, 0, 1, 2]], 7))
    frames = [
        {"rotationsDatas": [{"boneRotation": list(bone)} for bone in frame.tolist()]} for frame in text
    ]
    return {"bones": list(rig.names), "samplingRate": repr(1.0 / motion.fps), "animData": frames}
