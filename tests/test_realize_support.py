"""Synthetic skeleton, clips and plans for the realisation tests (and sanity checks of them)."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from converter.avatar import load_avatar_skeleton
from converter.dictionary.base import Dictionary, Entry
from converter.face import ARKIT_BLENDSHAPES
from converter.gloss import GlossRef
from converter.motion import Motion
from converter.timeline.plan import ArmOverride, Plan, PlannedRow

FPS = 60.0


def _clip(skeleton, frames: int, phase: float, both: bool, head: bool) -> Motion:
    T = frames
    u = np.linspace(0, 1, T)
    rot = skeleton.rest_pose(T)

    def put(role, rotvecs):
        rot[:, skeleton.role_index(role)] = Rotation.from_rotvec(rotvecs).as_quat()

    wave = np.sin(2 * np.pi * u + phase)
    # right arm raised forward, elbow bent, waving; hand flexing; fingers curling
    put("rightShoulder", np.stack([0 * u, 0.1 * wave, -0.1 + 0.05 * wave], 1))
    put("rightUpperArm", np.stack([-0.9 + 0.2 * wave, 0.3 * u, -0.9 + 0.1 * wave], 1))
    put("rightLowerArm", np.stack([-0.2 * wave, 1.2 + 0.3 * wave, 0 * u], 1))
    put("rightHand", np.stack([0.3 * wave, 0.2 * u, 0.1 * wave], 1))
    put("rightIndexProximal", np.stack([0 * u, 0 * u, -0.8 * u], 1))
    if both:
        put("leftUpperArm", np.stack([-0.8 + 0.2 * wave, -0.3 * u, 0.9 - 0.1 * wave], 1))
        put("leftLowerArm", np.stack([0.2 * wave, -1.1 - 0.3 * wave, 0 * u], 1))
        put("leftHand", np.stack([0.2 * wave, -0.2 * u, -0.1 * wave], 1))
    if head:
        put("head", np.stack([0.3 * wave, 0.1 * u, 0 * u], 1))
    put("spine", np.stack([0.05 * wave, 0 * u, 0.02 * u], 1))
    put("chest", np.stack([0.05 * wave, 0.05 * u, 0 * u], 1))
    root = np.broadcast_to(skeleton.offsets[0], (T, 3)).copy()
    root[:, 0] += 0.01 * wave
    face = np.zeros((T, len(ARKIT_BLENDSHAPES)))
    face[:, 23] = 0.5 + 0.4 * wave  # mouthSmileLeft
    face[:, 1] = u  # eyeLookDownLeft
    return Motion(skeleton, FPS, rot, root, face)


def synthetic_dictionary() -> Dictionary:
    sk = load_avatar_skeleton()
    specs = {"WAVE": (49, 0.0, False, False), "BOTH": (61, 1.0, True, False), "NOD": (37, 2.0, False, True)}
    clips = {GlossRef("signs", k): _clip(sk, *v) for k, v in specs.items()}
    entries = [Entry(g, m.frames, m.fps) for g, m in clips.items()]
    return Dictionary(sk, entries, lambda e: clips[e.gloss], name="synthetic")


def row(n, gloss, start, end, speed=1.0, hold=False, inflections=None, arms=(), part=None):
    g = None if gloss is None else GlossRef("signs", gloss)
    return PlannedRow(row=n, gloss=g, text=gloss or "<HOLD>", start=start, end=end, speed=speed, hold=hold,
                      inflections=inflections or {}, arms=arms, part=part)


def plan(*rows) -> Plan:
    return Plan(rows=tuple(rows), duration=max(r.end for r in rows), fps=FPS)


def two_rows(inflections=None) -> Plan:
    return plan(row(1, "WAVE", 0.2, 1.0, inflections=inflections), row(2, "BOTH", 1.5, 2.5))


__all__ = ["ArmOverride", "plan", "row", "synthetic_dictionary", "two_rows"]


def test_synthetic_clips_are_on_the_avatar_skeleton():
    d = synthetic_dictionary()
    for g in d.glosses():
        clip = d.clip(g)
        assert clip.skeleton is d.skeleton
        assert np.allclose(np.linalg.norm(clip.rotations, axis=-1), 1)
        assert clip.face.max() <= 1 and clip.face.min() >= 0
