"""Upstream's animation JSON (MMS-SPEC section 5): local rotations per frame and bone, as strings."""

from __future__ import annotations

import numpy as np

from ..motion import Motion


def write_upstream_json(motion: Motion) -> dict:
    """{"bones": [...], "samplingRate": "1/fps", "animData": [{"rotationsDatas": [{"boneRotation":
    [w, x, y, z]}, ...one per bone]}, ...one per frame]}; quaternions as strings, like upstream."""
    q = np.round(motion.rotations[..., [3, 0, 1, 2]], 7)
    text = np.char.mod("%.7g", q)
    frames = [
        {"rotationsDatas": [{"boneRotation": list(bone)} for bone in frame.tolist()]} for frame in text
    ]
    return {"bones": list(motion.skeleton.names), "samplingRate": repr(1.0 / motion.fps), "animData": frames}
