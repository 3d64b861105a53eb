"""A user's avatar for `/api/realize` and sign previews: the multipart part `rig` carries the avatar's
glTF JSON (its node tree, skins and VRM humanoid: the page sends what it loaded, without meshes or
buffers); the animation is retargeted onto that skeleton and its channels named after its nodes.

The server never fetches the avatar itself (no URL is followed); it only reads the document it is
given. Parsed skeletons are cached by the document's text.
"""

from __future__ import annotations

import functools
import json
import warnings
from dataclasses import dataclass

from flask import Request

from converter.importers.gltf_nodes import GltfError, gltf_skeleton, missing_role_warnings
from converter.skeleton import Skeleton

from .errors import ApiError

RIG_FIELD = "rig"
MAX_RIG_BYTES = 400_000
WHAT = "the avatar"


@dataclass(frozen=True, eq=False)
class AvatarRig:
    skeleton: Skeleton
    roles_from: str  # "VRMC_vrm", "VRM", or the rig profile detected from the joint names
    warnings: tuple[str, ...]

    def header(self) -> str:
        """The X-MMS-Avatar header: what was recognised and what the avatar cannot show (ASCII JSON)."""
        return json.dumps({"rig": self.roles_from, "joints": self.skeleton.joint_count,
                           "roles": len(self.skeleton.roles), "warnings": list(self.warnings)})


def _bad(message: str, hint: str = "send the avatar's glTF JSON (the GLB's JSON chunk) as the part 'rig'",
         ) -> ApiError:
    return ApiError.one(400, message, code="bad-avatar", field=RIG_FIELD, hint=hint)


def avatar_of(request: Request) -> AvatarRig | None:
    """The avatar rig the request sends (multipart part or form field `rig`), or None."""
    upload = request.files.get(RIG_FIELD) if request.files else None
    if upload is not None:
        data = upload.read(MAX_RIG_BYTES + 1)
    elif request.form and request.form.get(RIG_FIELD) is not None:
        data = request.form[RIG_FIELD].encode("utf-8")
    else:
        return None
    if len(data) > MAX_RIG_BYTES:
        raise _bad(f"{WHAT}'s glTF JSON is larger than {MAX_RIG_BYTES} bytes",
                   hint="send only its nodes, skins, scenes and VRM humanoid, not meshes or buffers")
    return parse_rig(data.decode("utf-8", errors="replace"))


@functools.lru_cache(maxsize=32)  # one page sends the same avatar with every realisation
def parse_rig(text: str) -> AvatarRig:
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as e:
        raise _bad(f"{WHAT}'s rig is not JSON ({e.msg} at character {e.pos})") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("nodes"), list) or not doc["nodes"]:
        raise _bad(f"{WHAT}'s rig is not a glTF document with nodes")
    import pygltflib as gl

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # pygltflib warns about every field a reduced document lacks
            gltf = gl.GLTF2.from_dict(doc)
        found = gltf_skeleton(gltf, WHAT)
    except GltfError as e:
        raise _bad(str(e)) from None
    except (AttributeError, KeyError, TypeError, ValueError) as e:
        raise _bad(f"{WHAT}'s glTF nodes cannot be read ({type(e).__name__}: {e})") from None
    sk = found.skeleton
    if not sk.roles:
        raise _bad(f"{WHAT}'s skeleton was not recognised: no VRM humanoid and no known rig's bone names",
                   hint="use a VRM 1.0 avatar or a rig with Mixamo, VRM, MPFB or upstream Bone_* names")
    return AvatarRig(sk, found.roles_from, (*found.warnings, *missing_role_warnings(sk, WHAT)))
