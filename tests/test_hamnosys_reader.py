"""The HamNoSys reader: symbol table, tokens, the typed description, errors, SiGML."""

from __future__ import annotations

import zipfile

import pytest

from converter.hamnosys import HamNoSysError, parse_hamnosys
from converter.hamnosys.sigml import SiGMLError, read_sigml
from converter.hamnosys.symbols import BY_CODE, to_text


def ham(*names: str) -> str:
    return to_text(list(names))


def test_symbol_table_matches_the_hamnosys_wheel():
    from converter.wheels import cached_wheel

    try:
        wheel = cached_wheel("hamnosys", "0.1.0")
    except Exception as exc:  # no registry here: the comparison cannot run
        pytest.skip(f"hamnosys 0.1.0 wheel not available: {exc}")
    with zipfile.ZipFile(wheel) as z:
        text = z.read("hamnosys/data/conversion_dict.txt").decode("utf-8")
    theirs = {}
    for line in text.splitlines():
        if "," in line:
            name, code = line.split(",", 1)
            theirs[int(code.split()[0], 16)] = name.strip()
    assert theirs == {c: s.name for c, s in BY_CODE.items()}


def test_one_handed_sign_is_described():
    s = parse_hamnosys(
        ham(
            "hamfinger2",
            "hamthumboutmod",
            "hamextfingeru",
            "hampalml",
            "hamchest",
            "hamtouch",
            "hammoveo",
            "hamsmallmod",
            "hamrepeatfromstart",
        )
    )
    assert s.complete and not s.two_handed
    hs = s.dominant.handshape
    assert (hs.base, hs.thumb) == ("finger2", "out")
    assert (s.dominant.orientation.extfinger, s.dominant.orientation.palm) == ("u", "l")
    assert (s.location.site, s.location.contact) == ("chest", "touch")
    (act,) = s.actions
    assert act.movement.kind == "straight" and act.movement.direction == "o" and act.movement.size == "small"
    assert act.repeat == ("fromstart",)


def test_two_handed_symmetric_and_split_configurations():
    s = parse_hamnosys(
        ham(
            "hamsymmlr",
            "hamalternatingmotion",
            "hamflathand",
            "hamextfingero",
            "hampalmd",
            "hamshoulders",
            "hamlrat",
            "hamcircleo",
        )
    )
    assert s.symmetry == "lr" and s.alternating and s.location.side == "at"
    assert s.actions[0].movement.kind == "circle"
    s = parse_hamnosys(
        ham(
            "hamparbegin",
            "hamfinger2",
            "hamextfingero",
            "hampalmd",
            "hamplus",
            "hamflathand",
            "hamextfingerr",
            "hampalmu",
            "hamparend",
            "hampalm",
            "hamtouch",
            "hammoveo",
        )
    )
    assert s.nondominant.handshape.base == "flathand"
    assert s.relation.hand.part == "palm" and s.relation.contact == "touch"


def test_handshape_details_and_changes():
    s = parse_hamnosys(
        ham(
            "hamflathand",
            "hamthumbacrossmod",
            "hampinky",
            "hamfingerhookmod",
            "hamextfingerul",
            "hampalmdl",
            "hamforehead",
            "hamparbegin",
            "hammovedr",
            "hamreplace",
            "hamfist",
            "hamextfingerl",
            "hamparend",
        )
    )
    assert s.complete
    assert (
        s.dominant.handshape.fingers[0].fingers == (5,) and s.dominant.handshape.fingers[0].bend == "hooked"
    )
    par = s.actions[0]
    assert par.kind == "par" and par.items[1].movement.change.handshape.base == "fist"


def test_compound_parts_follow_each_other():
    s = parse_hamnosys(
        ham(
            "hamfist",
            "hamextfingeru",
            "hampalml",
            "hamchin",
            "hammoved",
            "hamplus",
            "hamflathand",
            "hamextfingero",
            "hampalmd",
            "hamchest",
        )
    )
    assert s.continuation is not None and s.continuation.dominant.handshape.base == "flathand"


def test_unsupported_symbols_are_named_with_their_position_not_guessed():
    text = ham(
        "hamsymmlr",
        "hamfingerstraightmod",
        "hamflathand",
        "hamextfingero",
        "hamorirelative",
        "hampalmd",
        "hamchest",
    )
    s = parse_hamnosys(text)
    assert not s.complete
    assert [(p.position, p.symbol) for p in s.problems] == [
        (1, "hamfingerstraightmod"),
        (4, "hamorirelative"),
    ]


@pytest.mark.parametrize(
    ("text", "pos", "what"),
    [
        ("\ue001\ue020x", 2, "U+0078"),
        (ham("hamflathand", "hamextfingero", "hampalmd", "hamparbegin", "hammoveo"), 3, "hamparbegin"),
        (ham("hamflathand", "hamextfingero", "hampalmd", "hamseqend"), 3, "hamseqend"),
        (ham("hamchest", "hammoveo"), 0, "hamchest"),
    ],
)
def test_malformed_hamnosys_names_position_and_symbol(text, pos, what):
    with pytest.raises(HamNoSysError) as err:
        parse_hamnosys(text)
    assert err.value.position == pos and what in str(err.value)


HNS = """<?xml version="1.0"?>
<sigml>
 <hns_sign gloss="HAUS">
  <hamnosys_nonmanual><hnm_eyebrows tag="RB"/></hamnosys_nonmanual>
  <hamnosys_manual>
   <hamsymmlr/><hamflathand/><hamextfingeruo/><hampalml/><hamshoulders/><hamtouch/><hammoved/>
  </hamnosys_manual>
 </hns_sign>
 <hamgestural_sign gloss="WINKEN">
  <sign_manual>
   <handconfig handshape="flat" thumbpos="out" extfidir="u" palmor="d"/>
   <location_bodyarm location="shoulders" side="right_beside"/>
   <rpt_motion repetition="fromstart"><wristmotion motion="swinging"/></rpt_motion>
  </sign_manual>
 </hamgestural_sign>
</sigml>"""


def test_sigml_both_forms_read_into_the_same_descriptions_as_the_text():
    a, b = read_sigml(HNS)
    assert a.gloss == "HAUS" and a.description.nonmanual[0].tag == "RB"
    assert a.description.dominant == parse_hamnosys(a.hamnosys).dominant
    assert a.hamnosys == ham(
        "hamsymmlr", "hamflathand", "hamextfingeruo", "hampalml", "hamshoulders", "hamtouch", "hammoved"
    )
    assert b.description.dominant.handshape.thumb == "out"
    assert b.description.location.side == "beside"
    assert b.description.actions[0].repeat == ("fromstart",)


@pytest.mark.parametrize(
    ("doc", "words"),
    [
        (
            "<sigml><hns_sign><hamnosys_manual><hamflathand/><hamfoo/></hamnosys_manual></hns_sign></sigml>",
            ["line 1", "hamfoo"],
        ),
        (
            "<sigml>\n<hns_sign gloss='X'><hamnosys_manual><hamflathand/>\n<hamparbegin/>"
            "</hamnosys_manual></hns_sign></sigml>",
            ["line 2", "hamparbegin", "never closed"],
        ),
        ("<sigml><hns_sign>", ["line 1", "not well-formed"]),
        (
            "<sigml><hamgestural_sign><sign_manual><handconfig handshape='blob'/></sign_manual>"
            "</hamgestural_sign></sigml>",
            ["handconfig", "blob"],
        ),
    ],
)
def test_malformed_sigml_names_line_and_element(doc, words):
    with pytest.raises(SiGMLError) as err:
        read_sigml(doc)
    for w in words:
        assert w in str(err.value)
