"""POST /api/edit, the editor's one request per edit: the animation GLB carries the warnings (and the
hand paths when asked) in its root extras; an MMS with errors gets 400 {errors, warnings}. Also the
diagnostics it relays: an empty gloss is one error, a group the header lacks columns of names them once,
and the rows' arms and captions."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from converter.gltf import read_glb
from converter.writers.handpaths import read_hand_paths
from server import close_app, create_app

EXAMPLES = Path(__file__).resolve().parent.parent / "web" / "public" / "examples"


@pytest.fixture(scope="module")
def client():
    app = create_app()
    yield app.test_client()
    close_app(app)


def test_edit_answers_the_glb_with_its_warnings_and_on_request_the_paths(client) -> None:
    mms = b"maingloss,duration,transition\nINDEX,0.2,0.3\nNICHT,100%,0.3\n"  # 0.2 s: "plays faster" warning
    resp = client.post("/api/edit", data=mms, content_type="text/csv")
    assert resp.status_code == 200 and resp.mimetype == "model/gltf-binary"
    doc = read_glb(resp.data)
    warnings = doc.json["extras"]["warnings"]
    assert warnings and warnings[0]["row"] == 1 and warnings[0]["severity"] == "warning"
    assert "hand_paths" not in doc.json["extras"]
    assert [r["gloss"] for r in doc.json["animations"][0]["extras"]["rows"]] == ["INDEX", "NICHT"]
    with_paths = read_glb(client.post("/api/edit?paths=1", data=mms, content_type="text/csv").data)
    paths = read_hand_paths(with_paths)  # binary in the GLB (converter/writers/handpaths.py)
    assert {p["row"] for p in paths} == {1, 2} and all(len(p["after"]) == len(p["times"]) for p in paths)


def test_edit_answers_an_mms_with_errors_as_check_does(client) -> None:
    mms = b"maingloss,duration\nINDEX,-3\n,100%\n"
    resp = client.post("/api/edit", data=mms, content_type="text/csv")
    assert resp.status_code == 400
    errors = resp.get_json()["errors"]
    assert sorted((e["row"], e["column"], e["code"]) for e in errors) == [
        (1, "duration", "out-of-range"), (2, "maingloss", "empty-gloss")]  # an empty gloss: one error
    check = client.post("/api/check", data=mms, content_type="text/csv").get_json()["errors"]
    assert check == errors


def test_a_group_the_header_lacks_columns_of_names_them_once(client) -> None:
    mms = b"maingloss,headrotx,headroty\nINDEX,0.1,0.2\n"
    (e,) = client.post("/api/edit", data=mms, content_type="text/csv").get_json()["errors"]
    text = f"{e['message']} {e['hint']}"
    assert e["code"] == "incomplete-group" and text.count("headrotz") == 1 and len(text) < 120


def test_rows_carry_the_arms_and_a_hold_is_captioned_with_what_an_arm_signs(client) -> None:
    mms = (EXAMPLES / "SimultaneousGlosses.mms.csv").read_bytes()
    rows = read_glb(client.post("/api/edit", data=mms, content_type="text/csv").data).json[
        "animations"][0]["extras"]["rows"]
    by_row = {r["row"]: r for r in rows}
    assert by_row[2]["arms"] == [{"side": "dom", "gloss": "INDEX", "hold": False}]
    assert by_row[2]["caption"] == "INDEX"  # a <HOLD> row while the dominant hand signs INDEX
    assert by_row[4]["caption"] == "ZUG"
    assert "arms" not in by_row[1] and by_row[1]["caption"] == "ZUG"
    assert by_row[5]["caption"] == "KOMMEN(-von-hinten)"  # the other arm holds: the row's own gloss


def test_the_edit_paths_are_the_realisation_s_paths_as_float32(client) -> None:
    """The binary paths of /api/edit are those of /api/realize?format=paths (JSON, 5 digits): every row
    and side, the same points, the same times, and `before` where an inflection moved the wrist."""
    mms = (b"maingloss,duration,transition,domhandrelocx,domhandrelocy,domhandrelocz,domhandrelocax,"
           b"domhandrelocay,domhandrelocaz,domhandrelocsx,domhandrelocsy,domhandrelocsz\n"
           b"INDEX,100%,0.3,,,,,,,,,\nNICHT,100%,0.3,0,0.08,0,0,0,0,1,1,1\n")
    def post(url: str):
        return client.post(url, data=mms, content_type="text/csv")

    binary = read_hand_paths(read_glb(post("/api/edit?paths=1").data))
    text = post("/api/realize?format=paths").get_json()["hand_paths"]
    assert [(p["row"], p["side"]) for p in binary] == [(p["row"], p["side"]) for p in text]
    for b, t in zip(binary, text, strict=True):
        for key in ("times", "before", "after"):
            assert np.allclose(b[key], np.asarray(t[key], float), atol=2e-5), (b["row"], b["side"], key)
    moved = [(p["row"], p["side"]) for p in binary if not np.array_equal(p["before"], p["after"])]
    assert (2, "dom") in moved and all(row == 2 for row, _ in moved)
