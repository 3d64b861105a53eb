"""Non-manual signals realised on the demo dictionary: face recipes, spans, smooth onsets, nods and
shakes (rate by FFT), gaze following the hands (by the eye model of converter/nonmanual/eyes.py),
the hip inflection with planted feet, mirroring, the writers, and files without the columns."""

from __future__ import annotations

import json

import numpy as np
import pytest

from converter.dictionary import load_dictionary
from converter.gltf import read_glb
from converter.mms.nonmanual import BY_NAME, Choice
from converter.nonmanual import RAMP, build_spans, layer_nonmanuals
from converter.nonmanual import eyes as model
from converter.nonmanual.gaze import Eyes
from converter.nonmanual.metrics import feet_drift, gaze_error, head_turn, span_frames, spectrum_peak
from converter.nonmanual.recipes import recipe
from converter.pipeline import check
from converter.quat import quat_inv, quat_log, quat_mul, quat_rotate
from converter.realize import RealizeOptions, realize
from converter.realize.pose import Pose
from converter.realize.rig import Rig
from converter.writers import write_motion

D = load_dictionary(None)
FPS = 60.0
# Four rows: three signs that share a span (with gaps between them), then a rest.
ROWS = (("INDEX", "1.0", "0.5"), ("NICHT", "1.0", "0.2"), ("INDEX", "1.0", "0.2"),
        ("gest:PAUSENPOSITION", "0.5", "0.3"))


def mms(columns: str = "", cells: tuple[str, ...] = ("", "", "", "")) -> str:
    head = "maingloss,duration,transition" + (f",{columns}" if columns else "")
    lines = [",".join(r) + (f",{c}" if columns else "") for r, c in zip(ROWS, cells, strict=True)]
    return head + "\n" + "\n".join(lines) + "\n"


def span3(cell: str, columns: int = 1) -> tuple[str, ...]:
    """The same cell(s) on the first three rows, empty on the last."""
    return (cell, cell, cell, ",".join([""] * columns))


def realise(text: str, mirror: bool = False):
    r = check(text, D)
    assert r.ok, [str(e) for e in r.errors]
    return realize(r.plan, D, RealizeOptions(fps=FPS, mirror=mirror))


def glb_weights(data: bytes) -> np.ndarray:
    """(T, 52) face weights as the GLB stores them (normalised bytes)."""
    glb = read_glb(data)
    doc, blob = glb.json, glb.buffers[0]
    anim = doc["animations"][0]
    ch = next(c for c in anim["channels"] if c["target"]["path"] == "weights")
    acc = doc["accessors"][anim["samplers"][ch["sampler"]]["output"]]
    view = doc["bufferViews"][acc["bufferView"]]
    raw = np.frombuffer(blob, np.uint8, acc["count"], view.get("byteOffset", 0) + acc.get("byteOffset", 0))
    return raw.reshape(-1, 52) / 255.0


# -- spans ----------------------------------------------------------------------------------------
def test_consecutive_equal_rows_make_one_span_across_their_gaps() -> None:
    plan = check(mms("brows", ("raise", "raise", "furrow", "")), D).plan
    spans = build_spans(plan.rows)
    assert [(s.label, s.rows) for s in spans] == [("raise", (1, 2)), ("furrow", (3,))]
    first = spans[0]
    assert first.start == pytest.approx(plan.rows[0].start) and first.end == pytest.approx(plan.rows[1].end)
    split = build_spans(check(mms("brows", ("raise", "", "raise", "")), D).plan.rows)
    assert [s.rows for s in split] == [(1,), (3,)]  # a row without the marker ends the span


def test_a_compound_row_is_one_row_of_a_span_and_parameters_split_spans() -> None:
    text = "maingloss,duration,head,headrate\nfa:A-B,1.5,shake,\nINDEX,1.0,shake,\nNICHT,1.0,shake,3\n"
    plan = check(text, D).plan
    assert len(plan.rows) == 4  # fa:A and fa:B are parts of row 1
    spans = build_spans(plan.rows)
    assert [(s.rows, s.value[2]) for s in spans] == [((1, 2), 2.5), ((3,), 3.0)]


def test_the_envelope_is_on_over_the_span_and_eases_in_before_and_out_after() -> None:
    span = build_spans(check(mms("brows", span3("raise")), D).plan.rows)[0]
    t = np.arange(0, 5, 1 / FPS)
    e = span.envelope(t)
    assert np.all(e[(t >= span.start) & (t <= span.end)] == 1.0)
    assert np.all(e[(t <= span.start - RAMP) | (t >= span.end + RAMP)] == 0.0)
    assert 0.1 <= RAMP <= 0.2


# -- face -----------------------------------------------------------------------------------------
FACE_CASES = [("emotion", v) for v in BY_NAME["emotion"].values] + [
    (ch, v) for ch in ("brows", "eyes", "mouth") for v in BY_NAME[ch].values]


@pytest.mark.parametrize(("channel", "value"), FACE_CASES)
def test_mid_span_weights_are_the_recipe_times_intensity(channel: str, value: str) -> None:
    assert isinstance(BY_NAME[channel], Choice)
    if channel == "emotion":
        res = realise(mms("emotion,emotionintensity", span3(f"{value},0.6", 2)))
        want = recipe("emotion", value) * 0.6
    else:
        res = realise(mms(channel, span3(value)))
        want = recipe(channel, value)
    span = next(s for s in res.nonmanuals if s.channel == channel)
    m = res.motion
    # the middle of the first row (INDEX: the clip has no face weights of its own)
    k = int(round((res.motion.annotations[0].start + res.motion.annotations[0].end) / 2 * FPS))
    assert span.start <= k / FPS <= span.end
    assert np.abs(m.face[k] - want).max() < 1e-12
    stored = glb_weights(write_motion(m, "glb"))
    assert np.abs(stored[k] - want).max() <= 0.5 / 255 + 1e-9  # within the GLB's quantisation


def test_a_marker_layers_over_the_clips_own_face_weights() -> None:
    plain, raised = realise(mms()), realise(mms("brows", span3("raise")))
    k = int(round((raised.motion.annotations[1].start + raised.motion.annotations[1].end) / 2 * FPS))  # NICHT
    base = plain.motion.face[k]
    assert base.max() > 0.3  # NICHT has lowered brows of its own
    want = 1 - (1 - base) * (1 - recipe("brows", "raise"))
    assert np.abs(raised.motion.face[k] - want).max() < 1e-12
    assert raised.motion.face.max() <= 1.0


def test_no_dip_between_the_rows_of_a_span_and_smooth_onsets() -> None:
    res = realise(mms("eyes", span3("wide")))
    span = res.nonmanuals[0]
    col = int(np.argmax(recipe("eyes", "wide")))
    w = res.motion.face[:, col]
    assert np.all(w[span_frames(span, res.motion)] == 1.0)  # rows and the gaps between them
    dt = 1 / FPS
    # minimum-jerk: slope at most 1.875 / RAMP, curvature at most 5.78 / RAMP^2 (per unit weight)
    assert np.abs(np.diff(w)).max() <= 1.875 / RAMP * dt + 1e-9
    assert np.abs(np.diff(w, 2)).max() <= 5.78 / RAMP**2 * dt**2 + 1e-9
    before = res.motion.times < span.start - RAMP
    assert np.all(w[before] == 0.0)


# -- head -----------------------------------------------------------------------------------------
@pytest.mark.parametrize(("rate", "amplitude"), [(1.5, 0.15), (2.5, 0.2), (4.0, 0.3)])
def test_a_shake_turns_the_head_at_the_asked_rate_and_amplitude(rate: float, amplitude: float) -> None:
    res = realise(mms("head,headrate,headamplitude", span3(f"shake,{rate},{amplitude}", 3)))
    plain = realise(mms())
    span = res.nonmanuals[0]
    inside = span_frames(span, res.motion)
    yaw = head_turn(res.motion, plain.motion)[:, 1]
    assert abs(spectrum_peak(yaw[inside], FPS) - rate) <= 0.1 * rate
    assert np.abs(yaw[inside]).max() == pytest.approx(amplitude, rel=0.02)
    # and in the head's world yaw, recorded motion included
    h = res.motion.skeleton.index("head")
    q, _ = res.motion.world()
    fwd = quat_rotate(q[:, h], np.broadcast_to([0.0, 0.0, 1.0], (res.motion.frames, 3)))
    world_yaw = np.arctan2(fwd[:, 0], fwd[:, 2])
    assert abs(spectrum_peak(world_yaw[inside], FPS) - rate) <= 0.1 * rate


def test_a_nod_dips_the_head_by_its_amplitude_at_its_rate() -> None:
    res = realise(mms("head,headrate,headamplitude", span3("nod,2,0.15", 3)))
    pitch = head_turn(res.motion, realise(mms()).motion)[:, 0]  # about the head's left axis: chin down > 0
    inside = span_frames(res.nonmanuals[0], res.motion)
    assert pitch[inside].max() == pytest.approx(0.15, rel=0.02) and pitch[inside].min() > -1e-6
    assert abs(spectrum_peak(pitch[inside], FPS) - 2.0) <= 0.2


def test_a_shake_starts_and_ends_without_a_step_in_angular_velocity() -> None:
    rate, amp = 3.0, 0.2
    res = realise(mms("head,headrate,headamplitude", span3(f"shake,{rate},{amp}", 3)))
    h = res.motion.skeleton.index("head")
    q, _ = res.motion.world()
    qp, _ = realise(mms()).motion.world()
    # the layer's own angular velocity (the recorded motion's is the same in both)
    delta = quat_mul(q[:, h], quat_inv(qp[:, h]))
    omega = quat_log(quat_mul(quat_inv(delta[:-1]), delta[1:])) * FPS
    span = res.nonmanuals[0]
    w2 = (2 * np.pi * rate) ** 2
    bound = amp * (w2 + 2 * 1.875 / RAMP * 2 * np.pi * rate + 5.78 / RAMP**2) / FPS  # peak acceleration x dt
    assert np.linalg.norm(np.diff(omega, axis=0), axis=1).max() <= 1.05 * bound
    t = res.motion.times[:-1]
    quiet = (t < span.start - RAMP - 1 / FPS) | (t > span.end + RAMP)
    assert np.abs(omega[quiet]).max() < 1e-9  # no motion of the layer outside the span


# -- gaze -----------------------------------------------------------------------------------------
@pytest.mark.parametrize("mirror", [False, True])
@pytest.mark.parametrize("target", ["domhand", "ndomhand"])
def test_gaze_follows_the_hand_within_10_degrees_on_every_frame(target: str, mirror: bool) -> None:
    res = realise(mms("gaze", span3(target)), mirror=mirror)
    err = gaze_error(res.motion, res.nonmanuals[0], res.mirrored)
    assert len(err) > 150 and err.max() < 10.0


def test_gaze_at_the_addressee_and_in_a_direction() -> None:
    res = realise(mms("gaze", span3("addressee")))
    m = res.motion
    rig = Rig(m.skeleton)
    pose = Pose(m.skeleton, m.rotations, m.root_translation)
    eyes = Eyes(rig)
    k = span_frames(res.nonmanuals[0], m)
    d = quat_rotate(pose.world_quat(eyes.head)[k], model.pupil("left", m.face[k]))
    to = eyes.addressee - eyes.position(pose, "left")[k]
    cos = np.sum(d * to, axis=1) / np.linalg.norm(to, axis=1)
    assert np.degrees(np.arccos(np.clip(cos, -1, 1))).max() < 2.0
    for word, sign in (("left", 1), ("right", -1)):
        for mirror in (False, True):
            r = realise(mms("gaze", span3(word)), mirror=mirror)
            yaw = chest_gaze_yaw(r)
            want = sign * (-1 if mirror else 1)  # mirroring swaps the directions too
            assert np.all(np.sign(yaw) == want) and np.abs(yaw).min() > 0.25


def chest_gaze_yaw(res) -> np.ndarray:
    """Yaw (rad, + = the signer's left) of the left eye's gaze relative to the chest, over the span."""
    m = res.motion
    rig = Rig(m.skeleton)
    pose = Pose(m.skeleton, m.rotations, m.root_translation)
    k = span_frames(res.nonmanuals[0], m)
    d = quat_rotate(pose.world_quat(rig.joint("head"))[k], model.pupil("left", m.face[k]))
    local = quat_rotate(quat_inv(pose.world_quat(rig.joint("upperChest"))[k]), d)
    return np.arctan2(local[:, 0], local[:, 2])


# -- hips -----------------------------------------------------------------------------------------
@pytest.mark.parametrize("mirror", [False, True])
@pytest.mark.parametrize("values", ["0,0,0,0,0.3,0", "0,0,0,0,-0.5,0", "0,0,0,0.15,0,0", "0,0,0,0,0,0.12",
                                    "4,0,0,0,0,0", "0,-6,0,0,0,0", "0,0,5,0,0.3,0"])
def test_a_hip_inflection_keeps_the_feet_within_a_centimetre(values: str, mirror: bool) -> None:
    cols = "hiprelocx,hiprelocy,hiprelocz,hiprotx,hiproty,hiprotz"
    res = realise(mms(cols, span3(values, 6)), mirror=mirror)
    plain = realise(mms(), mirror=mirror)
    assert feet_drift(res.motion, plain.motion) < 0.01
    _, p = res.motion.world()
    _, p0 = plain.motion.world()
    head = res.motion.skeleton.index("head")
    assert np.linalg.norm(p[:, head] - p0[:, head], axis=1).max() > 0.01  # the upper body follows
    assert res.warnings == []


def test_a_hip_turn_beyond_the_legs_range_is_limited_with_a_warning() -> None:
    res = realise(mms("hiprotx,hiproty,hiprotz", span3("0,1.3,0", 3)))
    assert [(w["code"], w["row"], w["column"]) for w in res.warnings] == [("joint-limit", 1, "hiprot")]


def test_a_hip_turn_turns_the_upper_body_to_the_asked_side() -> None:
    for mirror, sign in ((False, 1), (True, -1)):
        res = realise(mms("hiprotx,hiproty,hiprotz", span3("0,0.3,0", 3)), mirror=mirror)
        q, _ = res.motion.world()
        k = span_frames(res.nonmanuals[0], res.motion)
        chest = res.motion.skeleton.index("spine_03")
        fwd = quat_rotate(q[k, chest], np.broadcast_to([0.0, 0.0, 1.0], (len(k), 3)))
        assert np.all(np.sign(fwd[:, 0]) == sign)  # + = towards the signer's left (+X)


# -- files without the columns, writers ------------------------------------------------------------
ALL_EMPTY = ("emotion,emotionintensity,brows,eyes,mouth,head,headamplitude,headrate,gaze,gazex,gazey,"
             "hiprelocx,hiprelocy,hiprelocz,hiprotx,hiproty,hiprotz")


@pytest.mark.parametrize("mirror", [False, True])
def test_a_file_without_the_columns_realises_byte_identically(mirror: bool) -> None:
    """The same rows with every extension column present but empty: the same bytes in every format
    (and no trace of the extension in the GLB)."""
    n = ALL_EMPTY.count(",")
    plain = realise(mms(), mirror=mirror).motion
    empty = realise(mms(ALL_EMPTY, span3(",".join([""] * (n + 1)), n + 1)), mirror=mirror).motion
    for fmt in ("glb", "bvh", "json"):
        assert write_motion(plain, fmt) == write_motion(empty, fmt), fmt
    doc = read_glb(write_motion(plain, "glb")).json
    assert "nonmanuals" not in doc["animations"][0]["extras"]


def test_the_layer_leaves_every_array_alone_without_spans() -> None:
    plan = check(mms(), D).plan
    res = realize(plan, D)
    m = res.motion
    rot, root, face = m.rotations.copy(), m.root_translation.copy(), m.face.copy()
    before = (rot.tobytes(), root.tobytes(), face.tobytes())
    assert layer_nonmanuals(plan.rows, Rig(D.skeleton), FPS, rot, root, face, []) == ()
    assert (rot.tobytes(), root.tobytes(), face.tobytes()) == before


def test_the_writers_carry_the_layer() -> None:
    text = mms("head,brows", span3("shake,furrow", 2))
    res, plain = realise(text), realise(mms())
    doc = read_glb(write_motion(res.motion, "glb")).json
    spans = doc["animations"][0]["extras"]["nonmanuals"]
    assert [(s["channel"], s["value"], s["rows"]) for s in spans] == [
        ("brows", "furrow", [1, 2, 3]), ("head", "shake 0.2 rad 2.5 Hz", [1, 2, 3])]
    assert json.loads(json.dumps(spans)) == spans
    for fmt in ("bvh", "json"):  # no face in these formats, but the head shakes
        assert write_motion(res.motion, fmt) != write_motion(plain.motion, fmt), fmt


# -- examples -------------------------------------------------------------------------------------
@pytest.mark.parametrize(("name", "want"), [
    ("negation", {("head", "shake 0.2 rad 2.5 Hz", (3, 4)), ("brows", "furrow", (3, 4)),
                  ("mouth", "pressed", (3, 4))}),
    ("yes-no-question", {("brows", "raise", (2, 3, 4)), ("eyes", "wide", (2, 3, 4)),
                         ("gaze", "addressee", (2, 3, 4))}),
    ("role-shift", {("gaze", "domhand", (2,)), ("gaze", "x 0.45 y 0.05 rad", (3, 4)),
                    ("hips", "reloc 0, 0, 2 cm; rot 0, 0.3, 0 rad", (3, 4)), ("emotion", "angry 0.7", (3, 4)),
                    ("eyes", "squint", (3, 4))}),
])
def test_the_examples_realise_their_spans_without_warnings(name: str, want: set) -> None:
    from mms_lexicon import EXAMPLES

    res = realise((EXAMPLES / f"{name}.mms.csv").read_text(encoding="utf-8"))
    assert {(s.channel, s.label, s.rows) for s in res.nonmanuals} == want
    assert res.warnings == []


def test_a_rig_with_eye_joints_turns_them_instead_of_the_weights() -> None:
    """Eye joints (leftEye/rightEye roles) are aimed at the hand; the eyeLook weights stay as recorded."""
    from converter.avatar.poses import raised_forearm
    from converter.skeleton import Skeleton
    from converter.timeline.plan import PlannedRow

    data = D.skeleton.to_dict()
    for name, side in (("eye_l", "left"), ("eye_r", "right")):
        data["joints"].append({"name": name, "parent": "head", "offset": model.EYE_OFFSET[side].tolist()})
        data["roles"][side + "Eye"] = name
    sk = Skeleton.from_dict(data)
    T = 120
    rot = sk.rest_pose(T)
    for name, q in raised_forearm(sk, "r").items():  # the right hand up in front of the chest
        rot[:, sk.index(name)] = q
    root = np.broadcast_to(sk.offsets[0], (T, 3)).copy()
    face = np.zeros((T, 52))
    rows = [PlannedRow(row=1, gloss=None, text="X", start=0.5, end=1.5, speed=1.0,
                       nonmanuals={"gaze": "domhand"})]
    spans = layer_nonmanuals(rows, Rig(sk), FPS, rot, root, face, [])
    assert face.max() == 0.0  # no weights: the joints do it
    pose = Pose(sk, rot, root)
    k = np.arange(int(0.5 * FPS), int(1.5 * FPS) + 1)
    palm_at = 0.5 * (pose.position(sk.index("hand_r")) + pose.position(sk.index("middle_01_r")))
    for eye in ("eye_l", "eye_r"):
        j = sk.index(eye)
        gaze = quat_rotate(pose.world_quat(j)[k], np.broadcast_to([0.0, 0.0, 1.0], (len(k), 3)))
        to = palm_at[k] - pose.position(j)[k]
        cos = np.sum(gaze * to, axis=1) / np.linalg.norm(to, axis=1)
        assert np.degrees(np.arccos(np.clip(cos, -1, 1))).max() < 1.0
    assert [s.channel for s in spans] == ["gaze"]
