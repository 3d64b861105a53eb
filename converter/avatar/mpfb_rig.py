"""The avatar's skeleton from MPFB2's `game_engine` rig JSON (Blender bone heads, Z-up).

Every joint's rest frame is world-aligned (identity rest rotation, as VRM 1.0 normalised bones), so a
local rotation is directly a rotation about world axes at rest, and the same numbers mean the same
motion on every world-aligned rig (BVH skeletons are world-aligned too).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ..skeleton import Skeleton

# MPFB game_engine bone -> VRM role. "_r" is the signer's right.
GAME_ENGINE_ROLES: dict[str, str] = {
    "hips": "pelvis", "spine": "spine_01", "chest": "spine_02", "upperChest": "spine_03",
    "neck": "neck_01", "head": "head",
}
for _side, _s in (("right", "r"), ("left", "l")):
    GAME_ENGINE_ROLES.update({
        f"{_side}Shoulder": f"clavicle_{_s}", f"{_side}UpperArm": f"upperarm_{_s}",
        f"{_side}LowerArm": f"lowerarm_{_s}", f"{_side}Hand": f"hand_{_s}",
        f"{_side}ThumbMetacarpal": f"thumb_01_{_s}", f"{_side}ThumbProximal": f"thumb_02_{_s}",
        f"{_side}ThumbDistal": f"thumb_03_{_s}",
        f"{_side}UpperLeg": f"thigh_{_s}", f"{_side}LowerLeg": f"calf_{_s}",
        f"{_side}Foot": f"foot_{_s}", f"{_side}Toes": f"ball_{_s}",
    })
    for _finger, _vrm in (("index", "Index"), ("middle", "Middle"), ("ring", "Ring"), ("pinky", "Little")):
        GAME_ENGINE_ROLES.update({
            f"{_side}{_vrm}Proximal": f"{_finger}_01_{_s}",
            f"{_side}{_vrm}Intermediate": f"{_finger}_02_{_s}",
            f"{_side}{_vrm}Distal": f"{_finger}_03_{_s}",
        })


def blender_to_gltf(p: np.ndarray) -> np.ndarray:
    """Blender (Z up, signer faces -Y) to glTF (Y up, signer faces +Z); left stays +X."""
    p = np.asarray(p, dtype=float)
    return np.stack([p[..., 0], p[..., 2], -p[..., 1]], axis=-1)


def skeleton_from_mpfb_rig(rig: Mapping, name: str = "mpfb-game-engine") -> tuple[Skeleton, np.ndarray]:
    """Skeleton (world-aligned rest) and the world shift that was applied (metres, glTF axes).

    The rig's `Root` bone head is the ground point between the feet; it is moved to the origin so
    the avatar stands on y = 0. Tails of leaf bones are not joints (glTF needs none).
    """
    order: list[str] = []
    pending = dict(rig)
    while pending:  # parents first, stable by name
        ready = sorted(n for n, b in pending.items() if not b["parent"] or b["parent"] in order)
        if not ready:
            raise ValueError("rig hierarchy has a cycle or a missing parent")
        order.extend(ready)
        for n in ready:
            del pending[n]
    heads = blender_to_gltf(np.array([rig[n]["head"]["default_position"] for n in order]))
    shift = -heads[order.index("Root")]
    heads = heads + shift
    index = {n: i for i, n in enumerate(order)}
    parents = np.array([index[rig[n]["parent"]] if rig[n]["parent"] else -1 for n in order])
    offsets = heads.copy()
    offsets[1:] = heads[1:] - heads[parents[1:]]
    skel = Skeleton(
        names=tuple(order),
        parents=parents,
        offsets=offsets,
        rest_rotations=np.tile([0.0, 0.0, 0.0, 1.0], (len(order), 1)),
        roles={r: j for r, j in GAME_ENGINE_ROLES.items() if j in index},
        name=name,
    )
    return skel, shift

