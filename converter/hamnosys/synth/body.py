"""Body locations measured on the default avatar's mesh (assets/avatar/avatar.glb), in the torso frame.

`BodyModel.load()` reads the skin and suit meshes at rest and measures, for each HamNoSys body site,
a surface point and its outward normal in the MMS torso frame (metres; origin at the upper chest
joint, +x back, +y up, +z the signer's left). Heights come from landmarks of the mesh (eyes, teeth,
the top of the head, the front-most point of the nose) and of the skeleton (shoulder, upper chest,
spine, hips joints); a point is the front-most (or side-most) surface vertex near that height.
docs/hamnosys.md lists the table (`location_table()`).

`site(name, side, hand)` gives the point for the dominant (right) or the non-dominant (left) hand:
"at" (hamlrat) moves it onto that side of the body part, "beside" (hamlrbeside) beside it.
`head_ellipsoid` is an ellipsoid inside the head (for the check that no hand enters it).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np
import pygltflib

from ...skeleton import Skeleton

AVATAR_GLB = Path(__file__).resolve().parents[3] / "assets" / "avatar" / "avatar.glb"
# Sideways offset of "at" (on the dominant side of the site) and of "beside", metres.
AT_OFFSET = {"head": 0.035, "trunk": 0.09}
BESIDE_GAP = 0.06  # beyond the body's outline at that height


@dataclass(frozen=True)
class Site:
    point: np.ndarray  # (3,) torso frame, metres
    normal: np.ndarray  # (3,) unit, outward
    region: str  # head | trunk | space


def _accessor(g: pygltflib.GLTF2, blob: bytes, index: int) -> np.ndarray:
    a = g.accessors[index]
    bv = g.bufferViews[a.bufferView]
    width = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}[a.type]
    dtype = {5126: np.float32, 5125: np.uint32, 5123: np.uint16, 5121: np.uint8}[a.componentType]
    start = (bv.byteOffset or 0) + (a.byteOffset or 0)
    return np.frombuffer(blob, dtype, a.count * width, start).reshape(a.count, width).astype(float)


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


class BodyModel:
    """The avatar's surface at rest and the measured sites (see the module docstring)."""

    def __init__(
        self, skin: np.ndarray, skin_normals: np.ndarray, parts: dict[str, np.ndarray], skeleton: Skeleton
    ) -> None:
        _, joints = skeleton.rest_world()
        self.origin = joints[skeleton.role_index("upperChest")]
        self.points = self._torso(skin)  # torso frame
        self.normals = _unit(self._torso_dir(skin_normals))
        self.parts = {k: self._torso(v) for k, v in parts.items()}
        self.joints = {r: self._torso(joints[skeleton.role_index(r)][None])[0] for r in skeleton.roles}
        self.sites = self._measure()

    # World (glTF: +Y up, faces +Z, left +X) -> torso frame (+x back, +y up, +z left).
    def _torso(self, p: np.ndarray) -> np.ndarray:
        q = np.asarray(p, float) - self.origin
        return np.stack([-q[:, 2], q[:, 1], q[:, 0]], axis=1)

    @staticmethod
    def _torso_dir(v: np.ndarray) -> np.ndarray:
        return np.stack([-v[:, 2], v[:, 1], v[:, 0]], axis=1)

    @classmethod
    @cache
    def load(cls, path: str | None = None) -> BodyModel:
        from ...avatar import load_avatar_skeleton

        g = pygltflib.GLTF2().load(str(path or AVATAR_GLB))
        blob = g.binary_blob()
        named = {m.name: m for m in g.meshes}
        materials = [m.name for m in g.materials]
        surfaces, normals, parts = [], [], {}
        for mesh_name in ("Body", "Suit"):
            for prim in named[mesh_name].primitives:
                pos = _accessor(g, blob, prim.attributes.POSITION)
                mat = materials[prim.material]
                parts[mat] = pos
                if mat in ("skin", "suit"):
                    surfaces.append(pos)
                    normals.append(_accessor(g, blob, prim.attributes.NORMAL))
        return cls(np.vstack(surfaces), np.vstack(normals), parts, load_avatar_skeleton())

    # -- measuring ---------------------------------------------------------------------------------
    def _band(
        self, y: float, z: float = 0.0, dy: float = 0.015, dz: float = 0.02, front: bool = True
    ) -> np.ndarray:
        """Indices of surface vertices near height y and lateral position z (torso frame)."""
        p = self.points
        m = (np.abs(p[:, 1] - y) < dy) & (np.abs(p[:, 2] - z) < dz)
        if front:
            m &= p[:, 0] < 0.0  # the front half
        return np.flatnonzero(m)

    def front_point(self, y: float, z: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """The front-most surface point near (y, z) and the mean normal there."""
        idx = self._band(y, z)
        if len(idx) == 0:
            idx = self._band(y, z, dy=0.03, dz=0.04)
        k = idx[np.argmin(self.points[idx, 0])]
        near = idx[np.linalg.norm(self.points[idx] - self.points[k], axis=1) < 0.02]
        return self.points[k].copy(), _unit(self.normals[near].mean(axis=0))

    def side_point(
        self, y: float, sign: float, x_range: tuple[float, float]
    ) -> tuple[np.ndarray, np.ndarray]:
        """The side-most point (towards +z if sign > 0) near height y, within a depth range."""
        p = self.points
        m = (
            (np.abs(p[:, 1] - y) < 0.012)
            & (p[:, 0] > x_range[0])
            & (p[:, 0] < x_range[1])
            & (p[:, 2] * sign > 0)
        )
        idx = np.flatnonzero(m)
        k = idx[np.argmax(p[idx, 2] * sign)]
        near = idx[np.linalg.norm(p[idx] - p[k], axis=1) < 0.02]
        return p[k].copy(), _unit(self.normals[near].mean(axis=0))

    def half_width(self, y: float) -> float:
        """How far the body reaches sideways at height y (arms excluded: within the trunk's depth)."""
        p = self.points
        m = (np.abs(p[:, 1] - y) < 0.015) & (np.abs(p[:, 2]) < 0.3) & (np.abs(p[:, 0] + 0.0) < 0.25)
        return float(np.abs(p[m, 2]).max()) if m.any() else 0.2

    def _measure(self) -> dict[str, Site]:
        j = self.joints
        eyes = self.parts["eyes"]
        eye_y = float(eyes[:, 1].mean())
        teeth = self.parts["teeth"]
        mouth_y = float(teeth[:, 1].mean())
        head = self.points[self.points[:, 1] > j["head"][1] - 0.06]
        top_y = float(head[:, 1].max())
        nose_k = np.argmin(np.where(np.abs(head[:, 2]) < 0.02, head[:, 0], np.inf))
        nose_y = float(head[nose_k, 1])
        chin_y = float(teeth[:, 1].min()) - 0.035
        shoulder_y = float((j["rightUpperArm"][1] + j["leftUpperArm"][1]) / 2)
        out: dict[str, Site] = {}

        def front(name: str, y: float, region: str, z: float = 0.0) -> None:
            p, n = self.front_point(y, z)
            out[name] = Site(p, n, region)

        front("forehead", eye_y + 0.045, "head")
        front("eyebrows", eye_y + 0.02, "head")
        front("eyes", eye_y, "head", z=-0.032)  # the right eye; mirrored for the left hand
        front("nose", nose_y, "head")
        front("nostrils", nose_y - 0.012, "head")
        front("lips", mouth_y, "head")
        front("tongue", mouth_y, "head")
        front("teeth", mouth_y, "head")
        front("chin", chin_y, "head")
        front("head", eye_y + 0.01, "head")  # the face as a whole: in front of it
        p, _ = self.front_point(chin_y)
        out["underchin"] = Site(p + np.array([0.03, -0.012, 0.0]), np.array([0.0, -1.0, 0.0]), "head")
        top = head[np.argmax(head[:, 1])]
        out["headtop"] = Site(np.array([top[0], top_y, 0.0]), np.array([0.0, 1.0, 0.0]), "head")
        p, n = self.front_point(nose_y - 0.005, z=-0.045)
        out["cheek"] = Site(p, n, "head")
        face_depth = (float(out["nose"].point[0]) + 0.03, float(out["nose"].point[0]) + 0.16)
        p, n = self.side_point(eye_y - 0.01, -1.0, face_depth)
        out["ear"] = Site(p, n, "head")
        p, n = self.side_point(eye_y - 0.035, -1.0, face_depth)
        out["earlobe"] = Site(p, n, "head")
        neck_y = (chin_y + shoulder_y) / 2 - 0.02
        front("neck", neck_y, "trunk")
        front("shoulders", shoulder_y - 0.03, "trunk")
        front("chest", (shoulder_y + j["upperChest"][1]) / 2 - 0.04, "trunk")
        front("stomach", float(j["spine"][1]) + 0.02, "trunk")
        front("belowstomach", float(j["hips"][1]) - 0.01, "trunk")
        sh = j["rightUpperArm"]
        above = self.points[
            (np.abs(self.points[:, 2] - sh[2]) < 0.03) & (np.abs(self.points[:, 0] - sh[0]) < 0.04)
        ]
        out["shouldertop"] = Site(
            np.array([sh[0], float(above[:, 1].max()), sh[2]]), np.array([0.0, 1.0, 0.0]), "trunk"
        )
        # Neutral signing space: in front of the chest, a forearm's length from the body.
        chest = out["chest"]
        out["neutralspace"] = Site(
            chest.point + np.array([-0.22, -0.05, 0.0]), np.array([-1.0, 0.0, 0.0]), "space"
        )
        return out

    # -- lookups -------------------------------------------------------------------------------------
    def site(self, name: str, side: str | None = None, hand: str = "right") -> Site:
        """A site for the right (dominant) or left hand, "at" / "beside" its side of the body part.

        KeyError for a site that is not measured (arm sites: they depend on the other arm's pose)."""
        base = self.sites[name]
        p, n = base.point.copy(), base.normal.copy()
        if name in ("eyes", "cheek", "ear", "earlobe", "shouldertop"):
            side = side or "at"  # these sites exist on both sides: the hand's own one
        if side == "at" and name not in ("eyes", "cheek", "ear", "earlobe", "shouldertop"):
            off = AT_OFFSET["head" if base.region == "head" else "trunk"]
            if name in ("headtop", "underchin") or base.region == "space":
                p = p + np.array([0.0, 0.0, -off])
            else:
                p, n = self.front_point(float(p[1]), -off)
        elif side == "beside":
            half = self.half_width(float(p[1])) if base.region != "head" else 0.085
            p = p + np.array([0.0, 0.0, -(half + BESIDE_GAP) - p[2]])
            p[0] = min(p[0] + 0.06, 0.0) if base.region != "space" else p[0]
            n = np.array([0.0, 0.0, -1.0])
        if hand == "left":
            p, n = p * [1, 1, -1], n * [1, 1, -1]
        return Site(p, n, base.region)

    @property
    def head_ellipsoid(self) -> tuple[np.ndarray, np.ndarray]:
        """An ellipsoid inside the head (centre, semi-axes; torso frame, metres): the head's box, shrunk
        until 99 % of the head's skin vertices lie outside it (the rest: mouth and eye sockets)."""
        chin = self.sites["chin"].point[1]
        head = self.points[self.points[:, 1] > chin + 0.01]
        band = head[np.abs(head[:, 1] - self.sites["eyes"].point[1]) < 0.01]
        lo = np.array([band[:, 0].min(), chin, -np.abs(band[:, 2]).max()])
        hi = np.array([band[:, 0].max(), head[:, 1].max(), np.abs(band[:, 2]).max()])
        centre, axes = (lo + hi) / 2, (hi - lo) / 2
        r = np.linalg.norm((head - centre) / axes, axis=1)
        return centre, axes * float(np.percentile(r, 1.0))


def location_table(body: BodyModel | None = None) -> list[tuple[str, str, np.ndarray, np.ndarray]]:
    """(site, region, point cm, normal) rows, for the documentation."""
    b = body or BodyModel.load()
    return [
        (k, s.region, s.point * 100.0, s.normal)
        for k, s in sorted(b.sites.items(), key=lambda kv: -kv[1].point[1])
    ]
