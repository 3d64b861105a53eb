"""Motion: what the engine computes and the writers write. Arrays, frames x joints."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .face import ARKIT_BLENDSHAPES
from .skeleton import Skeleton


@dataclass(frozen=True)
class Annotation:
    """Which MMS row plays when (for timelines, subtitles and gloss events)."""

    row: int  # 1-based data row of the MMS
    gloss: str  # as written in the MMS (class prefix included)
    start: float  # seconds
    end: float  # seconds
    hold: bool = False
    part_of: int | None = None  # compound parts: the row they belong to
    inflections: tuple[str, ...] = ()
    nonmanuals: tuple[tuple[str, object], ...] = ()  # the row's non-manual cells (converter/mms/nonmanual.py)
    arms: tuple[tuple[str, str, bool], ...] = ()  # domarm / ndomarm: (side, gloss as written, hold)


@dataclass(frozen=True, eq=False)
class Motion:
    """Sampled motion on one skeleton. Frame k is at time k / fps (frame 0 at time 0).

    rotations: (T, J, 4) local joint rotations, xyzw, rest included (rest pose = skeleton.rest_rotations)
    root_translation: (T, 3) world position of the root joint, metres
    face: (T, 52) ARKit blendshape weights in `ARKIT_BLENDSHAPES` order, 0..1
    """

    skeleton: Skeleton
    fps: float
    rotations: np.ndarray
    root_translation: np.ndarray
    face: np.ndarray
    annotations: tuple[Annotation, ...] = field(default=())

    def __post_init__(self) -> None:
        T = self.rotations.shape[0]
        J = self.skeleton.joint_count
        if self.rotations.shape != (T, J, 4):
            raise ValueError(f"rotations must be (T, {J}, 4), got {self.rotations.shape}")
        if self.root_translation.shape != (T, 3):
            raise ValueError(f"root_translation must be ({T}, 3), got {self.root_translation.shape}")
        if self.face.shape != (T, len(ARKIT_BLENDSHAPES)):
            raise ValueError(f"face must be ({T}, 52), got {self.face.shape}")
        if not self.fps > 0:
            raise ValueError("fps must be positive")

    @property
    def frames(self) -> int:
        return int(self.rotations.shape[0])

    @property
    def duration(self) -> float:
        """Seconds from the first to the last frame."""
        return (self.frames - 1) / self.fps if self.frames else 0.0

    @property
    def times(self) -> np.ndarray:
        return np.arange(self.frames) / self.fps

    def world(self) -> tuple[np.ndarray, np.ndarray]:
        """World rotations (T, J, 4) and positions (T, J, 3)."""
        return self.skeleton.fk(self.rotations, self.root_translation)

    def with_(self, **changes) -> Motion:
        return replace(self, **changes)

    @classmethod
    def rest(cls, skeleton: Skeleton, frames: int = 1, fps: float = 60.0) -> Motion:
        return cls(
            skeleton=skeleton,
            fps=fps,
            rotations=skeleton.rest_pose(frames),
            root_translation=np.broadcast_to(skeleton.offsets[0], (frames, 3)).copy(),
            face=np.zeros((frames, len(ARKIT_BLENDSHAPES))),
        )
