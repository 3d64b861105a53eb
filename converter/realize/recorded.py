"""What the recordings say at each frame of a timeline, and which frames realisation edited.

The guards that keep hands apart (contact.py) may act only where our edits (inflections, arm
overrides, holds, non-manual turns of the body, transitions, lead-in and lead-out) make a hand
overlap more than the recording itself does at that frame: recorded motion is never touched, and a
row without inflection stays exactly its recording. `Recorded` carries, per output frame, the
recorded clip frame behind it (`source`, `position`; -1 for the frames the transitions make up) and
whether the frame was edited, and samples the recorded poses of any frames on demand (a copy of the
whole timeline would double the memory of a long MMS). The rest pose of the lead-in and lead-out is
the rest gesture's recorded first frame where the dictionary has one (played as recorded, as a row
of that gesture would be), else a pose of our own (OWN: nothing may overlap there).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..motion import Motion
from .resample import sample_many

MADE = -1  # source of a frame the transitions make up: the recordings on either side say what may overlap
OWN = -2  # source of a pose of our own (the lowered-arms rest pose): nothing may overlap


@dataclass
class Recorded:
    clips: list[Motion]
    source: np.ndarray  # (T,) int: index into clips, or MADE, or OWN
    position: np.ndarray  # (T,) float: the (fractional) frame of that clip
    edited: np.ndarray  # (T,) bool: frames realisation wrote (the guards may move only these)

    @classmethod
    def empty(cls, total: int) -> Recorded:
        return cls([], np.full(total, MADE, dtype=np.int64), np.zeros(total), np.zeros(total, bool))

    def sample(self, frames: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Recorded local rotations (n, J, 4) and root positions (n, 3) of `frames` (each with a
        source)."""
        frames = np.asarray(frames, dtype=np.int64)
        used, which = np.unique(self.source[frames], return_inverse=True)  # only the clips needed
        rot, root, _ = sample_many([self.clips[k] for k in used], which.ravel(), self.position[frames])
        return rot, root

    def neighbours(self, frames: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """For each of `frames`, the nearest frame at or before it and at or after it that is not
        made up (a recorded frame or one of our own poses; -1 where there is none on that side)."""
        T = len(self.source)
        has = self.source != MADE
        idx = np.arange(T)
        before = np.maximum.accumulate(np.where(has, idx, -1))
        after = np.minimum.accumulate(np.where(has, idx, T)[::-1])[::-1]
        after = np.where(after < T, after, -1)
        frames = np.asarray(frames, dtype=np.int64)
        return before[frames], after[frames]
