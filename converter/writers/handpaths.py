"""The hand paths of a realisation (RealizeResult.hand_paths) as binary data of the animation GLB.

The editor asks for them with every edit; as JSON they were some 40,000 numbers (a megabyte) to
format, parse and walk. Here they are two float32 VEC3 accessors the root `extras.hand_paths` points
to, and a small index:

    {"after": <accessor>, "before": <accessor>,            (before: only when a path has one)
     "paths": [{"row", "side": "dom" | "ndom", "frame", "count", "after", "before"?}, ...]}

Path p's points are `count` elements of the "after" accessor from element `after` (the wrist after
inflection, world metres); point i is at time (frame + i) / fps (the animation's fps). `before` (an
element offset into the "before" accessor) is there only for a path an inflection moved; without it
the path before inflection is the one after.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..gltf import Document, accessor_values
from ..realize.realize import HandPath

KEY = "hand_paths"


def add_hand_paths(doc: Document, paths: Sequence[HandPath], fps: float) -> dict:
    """Add `paths` to `doc` (two accessors) and return the index for its extras (see the docstring)."""
    index, after, before = [], [], []
    n_after = n_before = 0
    for p in paths:
        count = len(p.after)
        frame = round(float(p.times[0]) * fps) if count else 0
        entry: dict = {"row": int(p.row), "side": p.side, "frame": frame, "count": count, "after": n_after}
        after.append(p.after)
        n_after += count
        if p.before is not p.after and not np.array_equal(p.before, p.after):
            entry["before"] = n_before
            before.append(p.before)
            n_before += count
        index.append(entry)
    out: dict = {"paths": index}
    if n_after:
        out["after"] = doc.accessor(np.concatenate(after).astype(np.float32))
    if n_before:
        out["before"] = doc.accessor(np.concatenate(before).astype(np.float32))
    return out


def read_hand_paths(doc: Document, fps: float | None = None) -> list[dict]:
    """The paths of a GLB read back (read_glb): [{row, side, times, before, after}] with (n,) times and
    (n, 3) points, as RealizeResult.hand_paths has them (float32). `fps`: the animation's unless given."""
    data = (doc.json.get("extras") or {}).get(KEY)
    if not data:
        return []
    if fps is None:
        fps = float(doc.json["animations"][0]["extras"]["fps"])
    after = accessor_values(doc, data["after"]) if "after" in data else np.zeros((0, 3))
    before = accessor_values(doc, data["before"]) if "before" in data else np.zeros((0, 3))
    out = []
    for p in data["paths"]:
        n = int(p["count"])
        a = after[p["after"]: p["after"] + n]
        b = before[p["before"]: p["before"] + n] if "before" in p else a
        out.append({"row": p["row"], "side": p["side"], "times": (p["frame"] + np.arange(n)) / fps,
                    "before": b, "after": a})
    return out
