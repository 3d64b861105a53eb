"""Realisation against upstream's own output on the shared reference cases and dictionary.

Upstream's BVH exports (cases/<case>.bvh, same rig) are compared row by row: rows within one frame;
inside glosses, wrists in the Spine2 (upper chest) frame at the same phase of the row. Upstream lets
the hands pass through each other; where our hand-contact guard (converter/realize/contact.py) moves a
wrist for that reason, the frames are named (GUARDED) and checked for the reason instead."""

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from converter.bvh import read_bvh
from converter.dictionary import load_dictionary
from converter.pipeline import check
from converter.realize import realize, row_frames
from converter.realize.frames import AXES, mms_euler
from converter.realize.plausibility import overlap
from converter.realize.pose import Pose
from converter.realize.rest import REST_GLOSS
from converter.realize.rig import Rig
from converter.timeline.planner import PlanOptions

HAND_CASES = ("HandReloc-INDEX-X9", "HandRot-INDEX-X5", "HandsRelocAndScaled-NICHT-X3")
MOVED = 0.001  # m: a guard that moved a wrist by more than this takes the frame out of the comparison
# Rows where the hand-contact guard moves a wrist by more than MOVED: (rows in which the two hands
# met, rows it eases into or out of while a transition next to them passes one hand through the
# other). The reference INDEX clip's two hands meet in front of the belly (0.8 cm, as recorded); in
# rows 6, 8, 9 of HandReloc and 4-5 of HandRot an inflection moves them further into each other,
# and the guard takes them back to the recording's own overlap; upstream lets them pass. Rows whose
# inflection is zero (HandReloc row 5, HandRot row 3) are the recording and are never moved.
GUARDED = {
    # eased: row 7 since the transitions bound the arm's carried swing (converter/realize/transitions.py,
    # MAX_SWING): the hands now meet in the gap before row 7, no longer in the one before row 2
    "HandReloc-INDEX-X9": ({6, 8, 9}, {7}),
    "HandRot-INDEX-X5": ({4, 5}, set()),
    "HandsRelocAndScaled-NICHT-X3": (set(), set()),
}


@pytest.fixture(scope="module")
def ref(shared_dir):
    return shared_dir / "reference" / "upstream"


@pytest.fixture(scope="module")
def dictionary(ref):
    return load_dictionary(ref / "dictionary")


def _case(ref: Path, dictionary, name: str):
    plan, result, upstream, timeline = _case_result(ref, dictionary, name)
    return plan, result.motion, upstream, timeline


def _case_result(ref: Path, dictionary, name: str):
    timeline = json.loads((ref / "cases" / f"{name}.timeline.json").read_text())
    mode = "relative" if "--use-relative-time" in timeline["flags"] else "absolute"
    result = check(ref / "cases" / f"{name}.mms.csv", dictionary, PlanOptions(mode=mode))
    assert result.ok, [str(e) for e in result.errors]
    upstream = read_bvh(ref / "cases" / f"{name}.bvh").motion
    return result.plan, realize(result.plan, dictionary), upstream, timeline


def _moved(result, frames: int) -> dict[str, np.ndarray]:
    """Per side ("right" = dom, "left" = ndom), the frames a guard moved that wrist by > MOVED."""
    out = {"right": np.zeros(frames, bool), "left": np.zeros(frames, bool)}
    for a in result.adjustments:
        side = "right" if a.side == "dom" else "left"
        out[side][a.first : a.last + 1] |= a.moved > MOVED
    return out


def _wrists_in_spine2(motion, frames):
    sk = motion.skeleton
    q, p = motion.world()
    uc = sk.role_index("upperChest")
    frame = Rotation.from_quat(q[:, uc]) * AXES
    out = {}
    for side in ("right", "left"):
        j = sk.role_index(side + "Hand")
        local = frame.inv().apply(p[:, j] - p[:, uc])
        out[side] = np.stack([np.interp(frames, np.arange(len(local)), local[:, k]) for k in range(3)], 1)
    return out


def _cases(ref):
    return sorted(p.name[: -len(".mms.csv")] for p in (ref / "cases").glob("*.mms.csv"))


def test_every_case_places_rows_within_one_frame(ref, dictionary):
    for name in _cases(ref):
        plan, motion, _, timeline = _case(ref, dictionary, name)
        ours = [row_frames(r, motion.fps) for r in plan.rows]
        theirs = [(int(r["start_frame"]) - 1, int(r["end_frame"]) - 1) for r in timeline["rows"]]
        assert len(ours) == len(theirs), name
        diff = np.abs(np.array(ours) - np.array(theirs))
        assert diff.max() <= 1, (name, ours, theirs)


@pytest.mark.parametrize("name", HAND_CASES)
def test_wrist_paths_match_upstream_inside_glosses(ref, dictionary, name):
    plan, result, upstream, timeline = _case_result(ref, dictionary, name)
    motion = result.motion
    first = int(timeline["action_frame_range"][0])
    moved = _moved(result, motion.frames)
    needed = np.zeros(motion.frames, bool)
    for adj in result.adjustments:
        needed[adj.needed] = True
    errors, met, eased = [], set(), set()
    for ours, row in zip(plan.rows, timeline["rows"], strict=True):
        a, b = int(row["start_frame"]), int(row["end_frame"])
        u = np.linspace(0, 1, b - a + 1)  # the same phase of the row in both
        o0, o1 = row_frames(ours, motion.fps)
        at = o0 + u * (o1 - o0)
        mine = _wrists_in_spine2(motion, at)
        theirs = _wrists_in_spine2(upstream, np.arange(a, b + 1) - first)
        for side in mine:
            guarded = moved[side][np.round(at).astype(int)]
            errors.append(np.sum((mine[side] - theirs[side]) ** 2, axis=1)[~guarded])
            if guarded.any():
                (met if needed[o0 : o1 + 1].any() else eased).add(ours.row)
    assert (met, eased) == GUARDED[name], (
        f"{name}: the hand-contact guard moves the wrists in rows {sorted(met)} (the hands meet there) "
        f"and {sorted(eased)} (eased in or out next to a transition where they meet)")
    rms = float(np.sqrt(np.mean(np.concatenate(errors))))
    assert rms < 0.005, f"{name}: wrist RMS {rms * 100:.2f} cm (frames not moved by a guard)"


@pytest.mark.parametrize("name", HAND_CASES)
def test_where_the_guard_moves_a_wrist_upstream_passes_one_hand_through_the_other(ref, dictionary, name):
    """The reason for every guarded frame: in the rows the guard moves, upstream's own hands overlap
    (capsules, converter/realize/body.py) and ours no more than the recorded clip's do (INDEX's own
    0.8 cm; 1 mm of the guard's tolerance); each moved run names the frames where our hands met
    before it moved them."""
    plan, result, upstream, timeline = _case_result(ref, dictionary, name)
    first = int(timeline["action_frame_range"][0])
    rig = Rig(upstream.skeleton)

    def hands_overlap(motion):
        pose = Pose(motion.skeleton, motion.rotations, motion.root_translation)
        return overlap(rig.body.hand(pose, "dom"), rig.body.hand(pose, "ndom"))

    theirs, ours = hands_overlap(upstream), hands_overlap(result.motion)
    rows = dict(zip([r.row for r in plan.rows], timeline["rows"], strict=True))
    for row in GUARDED[name][0]:
        a, b = int(rows[row]["start_frame"]) - first, int(rows[row]["end_frame"]) - first
        assert theirs[a : b + 1].max() > 0.003, (name, row, "upstream's hands do not overlap here")
    recorded = max(float(hands_overlap(dictionary.clip(g)).max()) for g in {r.gloss for r in plan.rows})
    in_rows = np.zeros(len(ours), bool)
    for f0, f1 in result.spans:
        in_rows[f0 : f1 + 1] = True
    assert ours[in_rows].max() < max(0.003, recorded + 0.001), (name, "our hands overlap",
                                                                int(np.flatnonzero(in_rows)[np.argmax(ours[in_rows])]))
    # the lead-in and lead-out start from and return to the rest gesture as recorded (2.4 cm)
    rest = float(hands_overlap(dictionary.clip(REST_GLOSS)).max())
    assert ours.max() < max(0.003, recorded + 0.001, rest + 0.001), (name, int(np.argmax(ours)))
    for adj in result.adjustments:
        if adj.shift > MOVED:
            assert adj.reason == "hand-hand" and len(adj.needed), adj.to_dict()
            assert np.all((adj.needed >= adj.first) & (adj.needed <= adj.last)), adj.to_dict()


def test_hand_rotation_deltas_match_upstream(ref, dictionary):
    """HandRot: the hand's orientation in the Spine2 frame, ours vs upstream, mid-row."""
    plan, motion, upstream, timeline = _case(ref, dictionary, "HandRot-INDEX-X5")
    first = int(timeline["action_frame_range"][0])
    sk = motion.skeleton
    uc = sk.role_index("upperChest")

    def rel(m, f, side):
        q, _ = m.world()
        j = sk.role_index(side + "Hand")
        return (Rotation.from_quat(q[f, uc]) * AXES).inv() * Rotation.from_quat(q[f, j])

    for ours, row in zip(plan.rows, timeline["rows"], strict=True):
        o0, o1 = row_frames(ours, motion.fps)
        mid_up = (int(row["start_frame"]) + int(row["end_frame"])) // 2 - first
        u = (mid_up + first - int(row["start_frame"])) / (int(row["end_frame"]) - int(row["start_frame"]))
        mid = int(round(o0 + u * (o1 - o0)))
        for side in ("right", "left"):
            err = (rel(motion, mid, side).inv() * rel(upstream, mid_up, side)).magnitude()
            assert err < 0.1, (ours.row, side, err)  # rad (a frame of phase difference included)


def _plan_text(dictionary, text, result=False):
    """The motion of the rows (the lead-out to the rest pose after them cut off); with `result`, the
    realisation's result too."""
    checked = check(text.encode(), dictionary, PlanOptions(mode="relative"))
    assert checked.ok, [str(e) for e in checked.errors]
    res = realize(checked.plan, dictionary)
    sl = slice(res.spans[0][0], res.spans[-1][1] + 1)
    m = res.motion
    m = m.with_(rotations=m.rotations[sl], root_translation=m.root_translation[sl], face=m.face[sl])
    return (m, res) if result else m


def _one_row(dictionary, columns, values, result=False):
    head = "maingloss,duration,transition," + ",".join(columns)
    return _plan_text(dictionary, f"{head}\nINDEX,0.8,0,{','.join(str(v) for v in values)}\n", result)


def _base(dictionary, result=False):
    return _plan_text(dictionary, "maingloss,duration,transition\nINDEX,0.8,0\n", result)


def test_directions_measured_upstream_torso_head_shoulder(dictionary):
    """The README's measured directions, on the reference rig."""
    sk = dictionary.skeleton
    base = _base(dictionary)
    bq, bp = base.world()
    uc, hips, head = sk.role_index("upperChest"), sk.role_index("hips"), sk.role_index("head")
    pelvis = Rotation.from_quat(bq[:, hips]) * AXES

    # torso x = +5: the upper chest moves ~5 cm back (upstream 4.9)
    cols = ["torsorelocx", "torsorelocy", "torsorelocz", "torsorelocax", "torsorelocay", "torsorelocaz"]
    q, p = _one_row(dictionary, cols, [5, 0, 0, 0, 0, 0]).world()
    back = pelvis.inv().apply(p[:, uc] - bp[:, uc])[:, 0]
    assert np.all((back > 0.04) & (back < 0.055))
    # ay turns the chest toward the signer's left; az bows forward; ax bends to the left
    q, _ = _one_row(dictionary, cols, [0, 0, 0, 0, 0.3, 0]).world()
    front = Rotation.from_quat(q[:, uc]).apply([0, 0, 1])  # the chest's front, world +Z at rest
    front0 = Rotation.from_quat(bq[:, uc]).apply([0, 0, 1])
    assert np.all(np.cross(front0, front)[:, 1] > 0.2)  # turned about +up towards +X (left)
    q, _ = _one_row(dictionary, cols, [0, 0, 0, 0, 0, 0.3]).world()
    up = Rotation.from_quat(q[:, uc]).apply([0, 1, 0])
    up0 = Rotation.from_quat(bq[:, uc]).apply([0, 1, 0])
    assert np.all(np.sum((up - up0) * front0, axis=1) > 0.2)  # the top goes forward: a bow
    q, _ = _one_row(dictionary, cols, [0, 0, 0, 0.3, 0, 0]).world()
    up = Rotation.from_quat(q[:, uc]).apply([0, 1, 0])
    assert np.all(up[:, 0] - up0[:, 0] > 0.2)  # leans to the signer's left (+X)

    # headroty = +0.785 turns the face 45 degrees to the signer's left, all of it (upstream ~35)
    q, _ = _one_row(dictionary, ["headrotx", "headroty", "headrotz"], [0, 0.785, 0]).world()
    F = Rotation.from_quat(bq[:, head]) * AXES
    got = F.inv() * Rotation.from_quat(q[:, head]) * AXES
    assert (got * mms_euler(0, 0.785, 0).inv()).magnitude().max() < 1e-6
    # headrotz pitches the face down
    q, _ = _one_row(dictionary, ["headrotx", "headroty", "headrotz"], [0, 0, 0.4]).world()
    face = Rotation.from_quat(q[:, head]).apply([0, 0, 1])
    face0 = Rotation.from_quat(bq[:, head]).apply([0, 0, 1])
    assert np.all(face[:, 1] < face0[:, 1] - 0.2)

    # domshoulderrelocy = +3: the right shoulder joint shrugs up ~3 cm (torso axes)
    q, p = _one_row(dictionary, ["domshoulderrelocx", "domshoulderrelocy", "domshoulderrelocz"],
                    [0, 3, 0]).world()
    end = sk.role_index("rightUpperArm")
    torso = Rotation.from_quat(bq[:, uc]) * AXES
    lift = torso.inv().apply(p[:, end] - bp[:, end])
    assert np.all(lift[:, 1] > 0.02) and np.all(np.abs(lift[:, 1] - 0.03) < 0.01)


def test_hand_translation_on_the_reference_rig_moves_the_wrist_along_spine2_y(dictionary):
    """Frames where the hand-contact guard moved the right wrist in either motion (the INDEX clip's
    hands meet at its start and end) are left out; they are fewer than a third of the row."""
    cols = [f"domhandreloc{c}" for c in ("x", "y", "z", "ax", "ay", "az", "sx", "sy", "sz")]
    m, m_res = _one_row(dictionary, cols, [0, 10, 0, 0, 0, 0, 1, 1, 1], result=True)
    base, base_res = _base(dictionary, result=True)
    frames = np.arange(base.frames)
    guarded = _moved(m_res, m_res.motion.frames)["right"][frames] | \
        _moved(base_res, base_res.motion.frames)["right"][frames]
    assert guarded.mean() < 1 / 3, np.flatnonzero(guarded)
    shift = _wrists_in_spine2(m, frames)["right"] - _wrists_in_spine2(base, frames)["right"]
    kept = shift[~guarded]
    np.testing.assert_allclose(kept, np.broadcast_to([0, 0.1, 0], kept.shape), atol=2e-3)


def test_every_upstream_example_realises(shared_dir, dictionary):
    """On the reference dictionary, every example whose glosses it has."""
    done = 0
    for f in sorted((shared_dir / "mms-examples").glob("*.mms.csv")):
        result = check(f, dictionary, PlanOptions())
        if not result.ok:
            assert all(e.code in ("unknown-gloss", "gloss-unknown") or "no gloss" in e.message
                       for e in result.errors), (f.name, [str(e) for e in result.errors])
            continue
        motion = realize(result.plan, dictionary).motion
        assert motion.frames >= 1 and np.isfinite(motion.rotations).all(), f.name
        done += 1
    assert done >= 20


def test_every_upstream_example_realises_on_the_demo_dictionary(shared_dir):
    demo = load_dictionary()
    for f in sorted((shared_dir / "mms-examples").glob("*.mms.csv")):
        result = check(f, demo, PlanOptions())
        assert result.ok, (f.name, [str(e) for e in result.errors])
        res = realize(result.plan, demo)
        assert np.isfinite(res.motion.rotations).all(), f.name
        assert len(res.motion.annotations) == len(result.plan.rows)
