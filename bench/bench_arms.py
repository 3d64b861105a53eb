"""How human the arms and hands are, on every upstream example and every project example, on the demo
dictionary and on the reference BVH dictionary (converter/realize/plausibility.py).

    .venv/bin/python bench/bench_arms.py [SHARED_DIR] [--json]

Per case and dictionary, the MMS realised as written ("ours"), measured: frames with an elbow > 3 cm
behind the back plane while its wrist is in front, the deepest hand-hand and hand-body overlap of the
capsules (cm), frames with a joint beyond its range, frames with a swivel jump > 20 deg. The same
measures of the recorded clips the case plays (each clip alone, as recorded) say what the recordings
themselves do. A case passes when every count is 0 where the recorded clips' count is 0, and every
depth is within TOLERANCE, or within the recorded clips' own depth plus the contact guard's tolerance
(converter/realize/contact.py: where a recording overlaps, our edits may add no more than that).
Cases whose glosses a dictionary lacks are skipped. Last, the wrist speed at the recorded and the
authored letter clips' ends (`end_speeds`).
"""

from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.shared import shared_dir  # noqa: E402
from converter.dictionary import load_dictionary  # noqa: E402
from converter.pipeline import check  # noqa: E402
from converter.realize import realize  # noqa: E402
from converter.realize.contact import TOLERANCE as GUARD_TOLERANCE  # noqa: E402
from converter.realize.plausibility import measure  # noqa: E402
from converter.realize.rest import REST_GLOSS  # noqa: E402
from converter.timeline.planner import PlanOptions  # noqa: E402

TOLERANCE = 0.002  # m: overlaps below this count as contact, not penetration
COUNTS = ("elbow_behind", "joint_limits", "swivel_jumps")
DEPTHS = ("hand_hand", "hand_body")


def example_files(shared: Path) -> list[Path]:
    """Every upstream example and every project example."""
    return sorted((shared / "mms-examples").glob("*.mms.csv")) + sorted((ROOT / "examples").glob("*.mms.csv"))


def dictionaries(shared: Path) -> dict:
    reference = shared / "reference" / "upstream" / "dictionary"
    return {"demo": load_dictionary(), "reference": load_dictionary(reference)}


def clips_report(plan, dictionary) -> dict:
    """The recorded clips a plan plays (maingloss and arm overrides), each measured as recorded:
    counts summed, depths the deepest; and the rest gesture's first frame, where the dictionary has
    one (the lead-in and lead-out start from and return to it as recorded, converter/realize/rest.py)."""
    glosses = {r.gloss for r in plan.rows if r.gloss is not None}
    glosses |= {a.gloss for r in plan.rows for a in r.arms if a.gloss is not None}
    reports = [measure(dictionary.clip(g)) for g in sorted(glosses, key=str)]
    if REST_GLOSS in dictionary:
        rest = dictionary.clip(REST_GLOSS)
        first = rest.with_(rotations=rest.rotations[:1], root_translation=rest.root_translation[:1],
                           face=rest.face[:1])
        reports.append(measure(first))
    out = {k: sum(getattr(r, k) for r in reports) for k in COUNTS}
    out.update({k: max((getattr(r, k) for r in reports), default=-1.0) for k in DEPTHS})
    return out


def measure_case(path: Path, dictionary, options: PlanOptions | None = None) -> dict | None:
    """One example on one dictionary: the measures of the realisation ("ours") and of the recorded
    clips it plays ("recorded"); None when the dictionary lacks a gloss of the example."""
    result = check(path, dictionary, options or PlanOptions())
    if not result.ok:
        if all(e.code in ("unknown-gloss", "gloss-unknown") for e in result.errors):
            return None
        raise ValueError(f"{path.name}: {[str(e) for e in result.errors]}")
    return {"ours": measure(realize(result.plan, dictionary).motion),
            "recorded": clips_report(result.plan, dictionary)}


def passes(ours, recorded) -> list[str]:
    """The measures where `ours` fails: above zero (counts) or TOLERANCE (depths) and above the
    recorded clip's own figure (depths: plus the guard's tolerance)."""
    bad = [k for k in COUNTS if getattr(ours, k) > 0 and recorded[k] == 0]
    bad += [k for k in DEPTHS if getattr(ours, k) > max(TOLERANCE, recorded[k] + GUARD_TOLERANCE)]
    return bad


def measure_all(shared: Path) -> list[dict]:
    rows = []
    for dname, dictionary in dictionaries(shared).items():
        for path in example_files(shared):
            got = measure_case(path, dictionary)
            if got is None:
                continue
            rows.append({"case": path.name[: -len(".mms.csv")], "dictionary": dname,
                         "ours": got["ours"], "recorded": got["recorded"],
                         "fails": passes(got["ours"], got["recorded"])})
    return rows


def end_speeds(dictionary, cls: str) -> tuple[int, float, float]:
    """The dominant wrist's speed (m/s) over the first and over the last frame step of every clip
    of a gloss class: (clips, median, max) of the faster end. A transition carries a clip's end
    velocity on into the gap (converter/realize/transitions.py), so fast ends swing the made-up
    frames far."""
    import numpy as np

    from converter.realize.pose import Pose
    from converter.realize.rig import Rig

    fastest = []
    for g in dictionary.glosses():
        if g.cls != cls:
            continue
        clip = dictionary.clip(g)
        if clip.frames < 2:
            continue
        hand = Rig(clip.skeleton).arm("dom")["Hand"]
        w = Pose(clip.skeleton, clip.rotations, clip.root_translation, copy=False).position(hand)
        step = np.linalg.norm(np.diff(w[[0, 1, -2, -1]], axis=0)[[0, 2]], axis=1) * clip.fps
        fastest.append(float(step.max()))
    return len(fastest), float(np.median(fastest)) if fastest else 0.0, max(fastest, default=0.0)


def _cm(depth: float) -> str:
    return f"{100 * max(depth, 0.0):4.2f}"


def main() -> None:
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    shared = shared_dir(args[0] if args else None)
    t = time.perf_counter()
    rows = measure_all(shared)
    took = time.perf_counter() - t
    if "--json" in sys.argv:
        print(json.dumps([{"case": r["case"], "dictionary": r["dictionary"], "ours": r["ours"].row(),
                           "recorded": r["recorded"], "fails": r["fails"]} for r in rows], indent=1))
        return
    print(f"{'case':44} {'dict':9} {'elbow>3cm':>11} {'hand-hand cm':>13} {'hand-body cm':>13} "
          f"{'limits':>9} {'swivel':>9}  fails")
    for r in rows:
        o, c = r["ours"].row(), r["recorded"]
        print(f"{r['case']:44} {r['dictionary']:9} {o['elbow_behind']:5d} ({c['elbow_behind']:3d}) "
              f"{o['hand_hand_cm']:6.2f} ({_cm(c['hand_hand'])}) "
              f"{o['hand_body_cm']:6.2f} ({_cm(c['hand_body'])}) "
              f"{o['joint_limits']:4d} ({c['joint_limits']:3d}) "
              f"{o['swivel_jumps']:4d} ({c['swivel_jumps']:3d})  "
              f"{','.join(r['fails'])}")
    print("(in brackets: the recorded clips the case plays, each measured alone)")
    from converter.dictionary.load import DEMO_DICTIONARY

    letters = ROOT / "assets" / "dictionary" / "fingerspelling-gsg"
    for name, folder, cls in (("fingerspelling-gsg (recorded)", letters, "fa"),
                              ("demo (authored)", DEMO_DICTIONARY, "fa")):
        n, med, top = end_speeds(load_dictionary(folder), cls)
        print(f"wrist speed at the clip ends, {cls}: letters of {name}: {n} clips, median {med:.2f} m/s, "
              f"max {top:.2f} m/s")
    print(f"{sum(1 for r in rows if r['fails'])} of {len(rows)} cases fail; measured in {took:.1f} s; "
          f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")


if __name__ == "__main__":
    main()
