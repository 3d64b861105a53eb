"""The editor's example picker serves copies: they must stay the same as their sources."""

import json
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PUBLIC = ROOT / "web" / "public" / "examples"


def test_project_examples_are_copied_unchanged():
    for src in sorted((ROOT / "examples").glob("*.mms.csv")):
        assert (PUBLIC / src.name).read_bytes() == src.read_bytes(), src.name


def test_upstream_examples_are_copied_unchanged(shared_dir):
    for src in sorted((shared_dir / "mms-examples").glob("*.mms.csv")):
        assert (PUBLIC / src.name).read_bytes() == src.read_bytes(), src.name


def test_picker_index_lists_every_copy():
    index = json.loads((PUBLIC / "index.json").read_text(encoding="utf-8"))
    listed = {entry["file"] for entry in index}
    assert listed == {p.name for p in PUBLIC.glob("*.mms.csv")}
