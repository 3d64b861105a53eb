"""The guards of the made-up frames (limits.py: elbow range, elbows in front, wrists), run by run.

Each guard works on the runs of frames the transitions made up, and a run's result depends on its
own frames, the kept frame on either side of it and two things measured on the whole timeline: each
arm's hinge axis (on the played frames, inflected rows among them: an edit of any row moves it a
little) and where the arm solver's soft clamp starts (the largest stretch of the runs whose elbows
come near the back plane). So the elbow range (`limit_elbows`, a few milliseconds) runs whole, and
with `pieces` (pieces.py) the rest is looked up run by run under the digest of the run's frames
after it (most runs it leaves alone, whatever the hinge):
1. the run's stretch (`elbow_stretch`);
2. the elbows in front and the wrists (`keep_elbows_in_front`, `keep_wrists`), keyed also by the
   soft clamps of the sides whose elbows come near in the run.
The runs not found are computed together, in one call per guard: the same numbers as one call over
every run (each guard is per run given those values).
"""

from __future__ import annotations

import numpy as np

from .arm import soft_start
from .limits import (
    _runs,
    arm_world,
    elbow_changes,
    elbow_scan,
    elbow_stretch,
    keep_elbows_in_front,
    keep_wrists,
    limit_elbows,
)
from .pieces import PieceCache, digest
from .pose import Pose
from .rig import SIDES, Rig


def guard_made_up(rot: np.ndarray, root: np.ndarray, rig: Rig, made: np.ndarray, played: np.ndarray,
                  fps: float, pieces: PieceCache | None = None) -> None:
    """The three guards on the `made` frames of rot (T, J, 4) in place (hinges from `played`)."""
    if pieces is None:
        limit_elbows(rot, root, rig, made, played)
        keep_elbows_in_front(rot, root, rig, made, fps)
        keep_wrists(rot, rig, made)
        return
    frames = made[(made > 0) & (made < len(rot) - 1)]  # as each guard takes them
    if not len(frames):
        return
    lo, hi = _runs(frames)
    spans = [slice(int(frames[a]), int(frames[b]) + 1) for a, b in zip(lo, hi, strict=True)]
    around = [slice(s.start - 1, s.stop + 1) for s in spans]  # with the kept frame on either side
    keys = [digest(rot[w], root[w]) for w in around]
    world = _arm_world(rot, root, rig, spans, keys, pieces)
    changed = elbow_changes(rot, root, rig, frames, played, None, world)
    # the key of a run after the elbow range: the digest of its frames then (unchanged: the same)
    keys = [digest(rot[w], root[w]) if changed[a : b + 1].any() else k
            for w, k, a, b in zip(around, keys, lo, hi, strict=True)]

    def step(name: str, extra, compute, writes: bool) -> list:
        """Each run's value under (name, its digest, fps, extra(run)); the runs not found computed
        by compute(their frames) -> arrays with a row per run; with `writes`, the value starts with
        the run's rotations after compute, written back for the runs found."""
        computed: set[int] = set()

        def runs(todo: list[int]) -> list[tuple]:
            computed.update(todo)
            info = compute(np.concatenate([np.arange(spans[r].start, spans[r].stop) for r in todo]))
            return [((rot[spans[r]].copy(),) if writes else ()) + tuple(v[i : i + 1].copy() for v in info)
                    for i, r in enumerate(todo)]

        found = pieces.get_many([(name, k, float(fps), extra(r)) for r, k in enumerate(keys)], runs)
        if writes:
            for r, f in enumerate(found):
                if r not in computed:
                    rot[spans[r]] = f[0]
        return found

    scanned: list = [None, None]  # the frames the stretch looked at, and what it saw there

    def stretch(sel: np.ndarray) -> list[np.ndarray]:
        scanned[:] = sel, elbow_scan(rot, root, rig, sel)
        worst = elbow_stretch(rot, root, rig, sel, scanned[1])
        return [worst.get(side, np.full(len(_runs(sel)[0]), np.nan)) for side in SIDES]

    worst = step("stretch", lambda r: None, stretch, False)
    per_side = {side: np.array([f[k][0] for f in worst]) for k, side in enumerate(SIDES)}
    softs = {side: soft_start(np.nanmax(v)) if not np.all(np.isnan(v)) else None
             for side, v in per_side.items()}

    def front(sel: np.ndarray) -> list[np.ndarray]:
        # the same frames as the stretch's, unchanged since: its scan holds (the FK is not done twice)
        same = scanned[1] is not None and np.array_equal(scanned[0], sel)
        keep_elbows_in_front(rot, root, rig, sel, fps, softs, scanned[1] if same else None)
        keep_wrists(rot, rig, sel)
        return []

    step("front", lambda r: tuple(None if np.isnan(v[r]) else softs[s] for s, v in per_side.items()),
         front, True)


def _arm_world(rot: np.ndarray, root: np.ndarray, rig: Rig, spans: list[slice], keys: list[bytes],
               pieces: PieceCache) -> dict:
    """`elbow_changes`' `world` for the runs `spans` (their frames, then the kept frame before each
    run, then the one after), each run's part looked up in `pieces` under its digest `keys`."""
    sides = [s for s in SIDES if rig.arm_ready(s)]

    def compute(todo: list[int]) -> list[tuple]:
        sk = rig.skeleton
        frames = np.concatenate([np.arange(spans[r].start, spans[r].stop) for r in todo])
        ends = np.array([spans[r].start - 1 for r in todo] + [spans[r].stop for r in todo])
        pose = Pose(sk, rot[frames], root[frames], copy=False)
        kept = Pose(sk, rot[ends], root[ends], copy=False)
        inner = {s: arm_world(pose, rig, s) for s in sides}
        outer = {s: arm_world(kept, rig, s) for s in sides}
        at = np.concatenate([[0], np.cumsum([spans[r].stop - spans[r].start for r in todo])])
        parts = []
        for i in range(len(todo)):
            part = []
            for s in sides:  # per side: the run's four arrays, then the two kept frames' four
                part += [a[at[i] : at[i + 1]].copy() for a in inner[s]]
                part += [a[[i, len(todo) + i]].copy() for a in outer[s]]
            parts.append(tuple(part))
        return parts

    found = pieces.get_many([("arms", k) for k in keys], compute)
    world = {}
    for k, s in enumerate(sides):
        inner = [np.concatenate([f[8 * k + m] for f in found]) for m in range(4)]
        outer = [np.concatenate([f[8 * k + 4 + m][:1] for f in found] + [f[8 * k + 4 + m][1:] for f in found])
                 for m in range(4)]
        world[s] = (tuple(inner), tuple(outer))
    return world
