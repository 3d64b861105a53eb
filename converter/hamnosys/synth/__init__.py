"""Sign descriptions -> clips on the default avatar (see docs/hamnosys.md).

    synth = Synthesiser()                      # the default avatar's skeleton and measured body
    motion = synth.clip(description, gloss)    # rest -> preparation -> stroke -> retraction -> rest

Key poses come from `plan.plan_sign`; the clip is compiled by the demo dictionary's compiler
(converter/dictionary/demo/compile.py: minimum-jerk key interpolation, wrist paths, hand aiming,
finger angles), then both arms are solved again by the realiser's arm solver (`arms.solve_arms`,
converter.realize.arm: the elbow's swivel a person gives it, the back plane, the forearm's twist).
"""

from __future__ import annotations

from collections.abc import Callable

from ...dictionary.demo.compile import Rig, compile_sign
from ...dictionary.demo.spec import Sign
from ...gloss import GlossRef
from ...motion import Motion
from ...realize.rig import Rig as ArmRig
from ...skeleton import Skeleton
from ..model import SignDescription
from .arms import solve_arms
from .body import BodyModel
from .handshapes import UnsupportedHandshapeError
from .plan import State, UnsupportedSignError, plan_sign

FPS = 25.0  # the vocabulary's frame rate (the realiser resamples to any rate): keeps the folder small
# Wrist bend and forearm twist (degrees) the hand's orientation is kept within: a little inside the
# plausibility limits of converter/dictionary/demo/checks.py (95, 115).
WRIST_LIMITS = (88.0, 108.0)

__all__ = ["FPS", "UnsupportedHandshapeError", "UnsupportedSignError", "Synthesiser"]


class Synthesiser:
    def __init__(self, skeleton: Skeleton | None = None, body: BodyModel | None = None) -> None:
        if skeleton is None:
            from ...avatar import load_avatar_skeleton

            skeleton = load_avatar_skeleton()
        self.rig = Rig(skeleton)
        self.arm_rig = ArmRig(skeleton)
        self.body = body or BodyModel.load()

    def keys(
        self,
        desc: SignDescription,
        gloss: GlossRef,
        source: str = "",
        on_state: Callable[[str, State], object] | None = None,
    ) -> Sign:
        """The key poses (UnsupportedSignError / UnsupportedHandshapeError naming what cannot be made).
        `on_state("start", state)` receives the dominant hand at the start of the stroke."""
        return plan_sign(desc, self.rig, self.body, gloss, source, on_state)

    def compile(self, sign: Sign, fps: float = FPS) -> Motion:
        """The clip of key poses, its arms solved by converter.realize.arm (`arms.solve_arms`)."""
        return self.compile_many([sign], fps)[0]

    def compile_many(self, signs: list[Sign], fps: float = FPS) -> list[Motion]:
        """`compile` of several signs, their arms solved in one call (much faster than one by one)."""
        demo = [compile_sign(s, self.rig, fps, WRIST_LIMITS) for s in signs]
        return solve_arms(demo, self.arm_rig, WRIST_LIMITS)

    def clip(self, desc: SignDescription, gloss: GlossRef, fps: float = FPS) -> Motion:
        return self.compile(self.keys(desc, gloss), fps)
