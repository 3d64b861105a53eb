"""The plan: the contract between the planner and realisation (and the `check` output)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from ..gloss import GlossRef


@dataclass(frozen=True)
class ArmOverride:
    """`domarm`/`ndomarm`: that arm plays `gloss` (stretched to the row) or holds (`hold=True`)."""

    side: str  # "dom" or "ndom"
    gloss: GlossRef | None
    hold: bool = False
    text: str = ""  # as written in domarm / ndomarm
    start: float = 0.0  # seconds: the arm plays over the whole row (all parts of a compound)
    end: float = 0.0
    speed: float = 1.0  # the override clip's speed factor (its recording stretched to the row)


@dataclass(frozen=True)
class PlannedRow:
    row: int  # 1-based data row in the MMS (compound parts carry their row too)
    gloss: GlossRef | None  # None for a <HOLD> row
    text: str  # the gloss as written
    start: float  # seconds on the output timeline
    end: float  # seconds
    speed: float  # playback speed factor vs the recording (1 = nominal; 2 = twice as fast)
    hold: bool = False  # body frozen in the pose reached at the end of the previous row
    part: int | None = None  # compound: index of this part (0-based); None for a plain row
    parts: int = 1  # compound: how many parts the row has
    transition: float = 0.0  # seconds of transition before this row starts
    arms: tuple[ArmOverride, ...] = ()
    inflections: Mapping[str, tuple[float, ...]] = field(default_factory=dict)  # group -> values
    line: int = 0  # the MMS line as a spreadsheet shows it (header = 1)
    nominal: float | None = None  # seconds: the recording's length (None for holds / no dictionary)
    span: tuple[float, float] | None = None  # compound parts: the whole row's (start, end)
    nonmanuals: Mapping[str, object] = field(default_factory=dict)  # converter/mms/nonmanual.py values

    @property
    def duration(self) -> float:
        return self.end - self.start


@dataclass(frozen=True)
class Plan:
    rows: tuple[PlannedRow, ...]
    duration: float  # seconds, end of the last row
    fps: float = 60.0  # the planning grid (upstream's 60 fps)
    mode: str = "relative"  # "relative" or "absolute"
