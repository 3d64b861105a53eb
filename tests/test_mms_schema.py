"""The MMS format as data (converter/mms/schema.py): the committed web copy is current, the server
answers the same, and it says what the reader does (columns, aliases, groups, identities, bounds)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from converter.cameras import CAMERAS
from converter.mms import read_mms
from converter.mms.columns import ALL_COLUMNS, MODES
from converter.mms.schema import mms_schema
from converter.realize.inflect import IDENTITY_OF

ROOT = Path(__file__).resolve().parent.parent
COPY = ROOT / "web" / "src" / "generated" / "mms-schema.json"


def test_the_committed_schema_is_current() -> None:
    """scripts/mms_schema.py writes it; run it after changing converter/mms."""
    assert json.loads(COPY.read_text(encoding="utf-8")) == json.loads(json.dumps(mms_schema()))


def test_the_script_writes_the_same_text(tmp_path) -> None:
    out = tmp_path / "schema.json"
    subprocess.run([sys.executable, str(ROOT / "scripts" / "mms_schema.py"), "-o", str(out)], check=True,
                   capture_output=True)
    assert out.read_text(encoding="utf-8") == COPY.read_text(encoding="utf-8")


def test_the_schema_names_every_column_once() -> None:
    cols = mms_schema()["columns"]
    upstream = cols["gloss"] + cols["timing"] + cols["inflection"]
    assert tuple(upstream) == ALL_COLUMNS and len(upstream) == 46
    assert len(set(upstream + cols["nonmanual"])) == len(upstream) + len(cols["nonmanual"])


def test_group_identities_are_the_realisers() -> None:
    for g in mms_schema()["inflection_groups"]:
        assert tuple(c["identity"] for c in g["columns"]) == IDENTITY_OF[g["name"]], g["name"]
        assert [c["column"] for c in g["columns"]] == [g["name"] + c["axis"] for c in g["columns"]]


@pytest.mark.parametrize("group", [g["name"] for g in mms_schema()["inflection_groups"]])
def test_bounds_are_the_readers(group) -> None:
    """A value at a published bound reads; just past it is out of range."""
    spec = next(g for g in mms_schema()["inflection_groups"] if g["name"] == group)
    header = ",".join(["maingloss"] + [c["column"] for c in spec["columns"]])
    at = ",".join(["A"] + [str(c["max"]) for c in spec["columns"]])
    past = ",".join(["A"] + [str(c["max"] + 0.01) for c in spec["columns"]])
    assert read_mms(f"{header}\n{at}\n").ok
    past_table = read_mms(f"{header}\n{past}\n")
    assert {d.code for d in past_table.errors} == {"out-of-range"}


def test_aliases_modes_and_cameras() -> None:
    s = mms_schema()
    table = read_mms("MainGloss,DomGloss\nA,B\n")
    assert s["aliases"]["domgloss"] == "domarm" and table.rows[0].domarm == "B"
    assert tuple(s["modes"]) == MODES
    assert tuple(c["name"] for c in s["cameras"]) == CAMERAS and s["default_camera"] in CAMERAS


def test_the_server_answers_the_schema(tmp_path) -> None:
    from server import close_app, create_app

    app = create_app({"work_dir": str(tmp_path)})
    try:
        r = app.test_client().get("/api/schema")
        assert r.status_code == 200 and r.get_json() == json.loads(json.dumps(mms_schema()))
    finally:
        close_app(app)


def test_one_frame_rate_limit_for_the_cli_and_the_server(tmp_path, capsys) -> None:
    """converter/limits.py:MAX_FPS is published, and both the CLI and the server (even one configured
    higher) refuse a rate above it with an error naming fps."""
    from converter.limits import MAX_FPS
    from mms_player.cli import main
    from server import close_app, create_app

    assert mms_schema()["limits"]["max_fps"] == MAX_FPS
    mms = tmp_path / "a.mms.csv"
    mms.write_text("maingloss,duration\nINDEX,0.4\n")
    assert main(["realize", str(mms), "-o", str(tmp_path / "a.glb"), "--fps", str(MAX_FPS + 1)]) == 2
    assert f"between 1 and {MAX_FPS:g}" in capsys.readouterr().err
    app = create_app({"work_dir": str(tmp_path / "work"), "max_fps": 2 * MAX_FPS})
    try:
        r = app.test_client().post(f"/api/realize?format=glb&fps={MAX_FPS + 1:g}", data=mms.read_bytes(),
                                   content_type="text/csv")
        assert r.status_code == 400 and "fps" in json.dumps(r.get_json())
    finally:
        close_app(app)
