"""The HamNoSys synthesiser on representative signs: palm orientation relative to the fingers, the
handshape classes the SignWriting check compares, and the arms solved by converter.realize.arm."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from converter.dictionary.demo.checks import clip_problems, rest_problems
from converter.dictionary.demo.compile import compile_sign
from converter.gloss import GlossRef
from converter.hamnosys import parse_hamnosys
from converter.hamnosys.model import Handshape
from converter.hamnosys.symbols import to_text
from converter.hamnosys.synth import WRIST_LIMITS
from converter.hamnosys.synth.checks import body_problems
from converter.hamnosys.synth.handshapes import handshape_class, synth_handshape
from converter.hamnosys.synth.plan import palm_vector, vector
from converter.hamnosys.vocabulary import DURATIONS, Vocabulary
from converter.realize.pose import Pose


def ham(*names: str) -> str:
    return to_text(list(names))


SIGNS = {
    # both flat hands, fingers up and out, palms facing each other, at the shoulders, moving down
    "HAUS": ham("hamsymmlr", "hamflathand", "hamextfingeruo", "hampalml", "hamshoulders", "hamtouch",
                "hammoved"),
    # index up, palm left, touching the chin, a small movement out, twice
    "KINN": ham("hamfinger2", "hamthumbacrossmod", "hamextfingeru", "hampalml", "hamchin", "hamtouch",
                "hammoveo", "hamsmallmod", "hamrepeatfromstart"),
    # flat hand, fingers out, palm up (the forearm turned far), in front of the stomach, moving right
    "TABLETT": ham("hamflathand", "hamextfingero", "hampalmu", "hamstomach", "hammover"),
    # fist, fingers left, palm down, in front of the chest, a circle
    "KREIS": ham("hamfist", "hamthumbacrossmod", "hamextfingerl", "hampalmd", "hamchest", "hamcircleo"),
}


@pytest.fixture(scope="module")
def vocab() -> Vocabulary:
    return Vocabulary()


def test_palm_orientation_is_relative_to_the_extended_fingers():
    """HamNoSys' 8 palm codes say where the palm faces for fingers pointing out; other finger
    directions carry the palm along (torso frame: +x back, +y up, +z the signer's left)."""
    out, up = vector("o"), vector("u")
    np.testing.assert_allclose(palm_vector(out, "d"), [0, -1, 0], atol=1e-9)
    np.testing.assert_allclose(palm_vector(out, "l"), [0, 0, 1], atol=1e-9)
    np.testing.assert_allclose(palm_vector(up, "d"), [-1, 0, 0], atol=1e-9)  # away from the signer
    np.testing.assert_allclose(palm_vector(up, "u"), [1, 0, 0], atol=1e-9)  # towards the signer
    np.testing.assert_allclose(palm_vector(up, "l"), [0, 0, 1], atol=1e-9)
    for fingers in ("u", "ol", "ul", "do"):
        for palm in ("u", "d", "l", "r", "ul", "dr"):
            p = palm_vector(vector(fingers), palm)
            assert abs(np.dot(p, vector(fingers))) < 1e-9 and np.isclose(np.linalg.norm(p), 1.0)


@pytest.mark.parametrize(
    "shape, cls",
    [
        (Handshape("flathand"), "five-fingers"),
        (Handshape("flathand", thumb="across"), "four-fingers"),
        (Handshape("finger2", thumb="across"), "index"),
        (Handshape("finger2", thumb="out"), "index-thumb"),
        (Handshape("finger23spread", thumb="across"), "index-middle"),
        (Handshape("fist", thumb="across"), "thumb-fist"),
        (Handshape("finger2345", thumb="out"), "five-fingers"),
        (Handshape("pinch12open"), "index-thumb"),
    ],
)
def test_handshapes_fall_into_their_signwriting_groups(shape, cls):
    assert handshape_class(synth_handshape(shape)) == cls


def _solved(vocab: Vocabulary, text: str, gloss: str):
    desc = parse_hamnosys(text, gloss=gloss)
    assert desc.complete, desc.problems
    sign = vocab.synth.keys(desc, GlossRef("signs", gloss))
    demo = compile_sign(sign, vocab.synth.rig, 25.0, WRIST_LIMITS)  # the demo compiler's own arms
    return sign, demo, vocab.synth.compile(sign)


@pytest.mark.parametrize("gloss", sorted(SIGNS))
def test_arms_solved_by_the_realiser_reach_the_same_wrists_and_hands(vocab, gloss):
    """The arm solver of converter.realize.arm puts the wrists where the key poses ask, holds the
    hands' orientation (within the wrist's range), and keeps the rest pose at both ends."""
    _, demo, clip = _solved(vocab, SIGNS[gloss], gloss)
    sk = clip.skeleton
    _, want = demo.world()
    _, got = clip.world()
    q_want, _ = sk.fk(demo.rotations, demo.root_translation)
    q_got, _ = sk.fk(clip.rotations, clip.root_translation)
    for side in ("right", "left"):
        hand = sk.role_index(side + "Hand")
        miss = np.linalg.norm(got[:, hand] - want[:, hand], axis=-1)
        # a target near the arm's full reach is pulled in softly (converter.ik.soft_reach): mm
        assert miss.max() < 0.006
        turn = Rotation.from_quat(q_want[:, hand]).inv() * Rotation.from_quat(q_got[:, hand])
        turn = np.degrees(turn.magnitude())
        assert np.median(turn) < 1.0 and turn.max() < 25.0
    assert not rest_problems(clip, vocab.rest)
    assert not clip_problems(clip, vocab.rest, DURATIONS) + body_problems(clip, vocab.synth.body)


@pytest.mark.parametrize("gloss", sorted(SIGNS))
def test_elbows_hang_down_and_out_and_stay_in_front_of_the_back(vocab, gloss):
    """Where the hand is raised, the elbow lies below the shoulder-wrist line and out to the side,
    and never behind the back plane (converter.realize.body)."""
    _, _, clip = _solved(vocab, SIGNS[gloss], gloss)
    rig = vocab.synth.arm_rig
    pose = Pose(clip.skeleton, clip.rotations, clip.root_translation)
    up, left, back = rig.body.axes(pose)
    point, normal = rig.body.back_plane(pose)
    for side, out in (("dom", -left), ("ndom", left)):
        arm = rig.arm(side)
        s, e, w = (pose.position(arm[k]) for k in ("UpperArm", "LowerArm", "Hand"))
        raised = np.flatnonzero(np.sum((w - s) * up, -1) > -0.35)  # the hand up from its rest
        if not len(raised):
            continue
        axis = (w - s) / np.linalg.norm(w - s, axis=-1, keepdims=True)
        across = (e - s) - np.sum((e - s) * axis, -1, keepdims=True) * axis
        assert np.all(np.sum(across * -up, -1)[raised] > 0.0)  # below the line
        assert np.all(np.sum(across * out, -1)[raised] > -0.01)  # not in towards the body
        assert np.all(np.sum((e - point) * normal, -1) < 0.0)


def test_a_hooked_index_without_thumb_modifier_curls_onto_the_thumb(vocab):
    """finger2 + hooked, thumb unmarked (SCHLÜSSEL): the thumb lies along the hand under the curled
    index, its pad at the index's side; with the thumb across it stays folded over the fingers."""
    from converter.hamnosys.synth.hand_points import hand_points

    key = hand_points(vocab.synth.rig, "right", synth_handshape(Handshape("finger2", bend="hooked")))
    assert np.linalg.norm(key.named["Thumb.fingerpad"] - key.named["Index.fingerside"]) < 0.005
    across = synth_handshape(Handshape("finger2", thumb="across", bend="hooked"))
    pts = hand_points(vocab.synth.rig, "right", across)
    assert np.linalg.norm(pts.named["Thumb.fingerpad"] - pts.named["Index.fingerside"]) > 0.02


def test_arms_solved_together_equal_arms_solved_one_by_one(vocab):
    signs = [vocab.synth.keys(parse_hamnosys(t, gloss=g), GlossRef("signs", g)) for g, t in SIGNS.items()]
    together = vocab.synth.compile_many(signs)
    for sign, clip in zip(signs, together, strict=True):
        alone = vocab.synth.compile(sign)
        assert clip.frames == alone.frames
        np.testing.assert_allclose(clip.rotations, alone.rotations, atol=1e-9)


@pytest.mark.parametrize("gloss", ["KREIS", "TABLETT"])
def test_the_forearm_not_the_wrist_turns_to_hold_the_palm(vocab, gloss):
    """Palm up or down with the fingers out or across: the pronation or supination is the forearm's
    (converter.realize.arm), the wrist keeps the roll it has at rest."""
    from converter.quat import twist_angle

    _, _, clip = _solved(vocab, SIGNS[gloss], gloss)
    sk = clip.skeleton
    lo, hand = sk.role_index("rightLowerArm"), sk.role_index("rightHand")
    axis = sk.offsets[hand] / np.linalg.norm(sk.offsets[hand])
    rest = Rotation.from_quat(sk.rest_rotations[[lo, hand]])

    def roll(k: int, j: int) -> np.ndarray:  # the joint's twist about the forearm from its rest, degrees
        local = rest[k].inv() * Rotation.from_quat(clip.rotations[:, j])
        return np.degrees(twist_angle(local.as_quat(), axis))

    wrist, forearm = roll(1, hand), roll(0, lo)
    assert np.abs(wrist - wrist[0]).max() < 2.0
    assert np.abs(forearm - forearm[0]).max() > 40.0
