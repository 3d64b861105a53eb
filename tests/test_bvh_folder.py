"""BVH folder dictionaries: upstream layout, mapping files, lazy clips, and gloss text never as a path."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from converter.bvh import BvhFormat
from converter.dictionary import DictionaryError, load_dictionary
from converter.dictionary.bvh_folder import load_bvh_folder
from converter.gloss import GlossRef
from tests.test_bvh_io import synthetic_bvh


def _folder(tmp_path: Path) -> Path:
    root = tmp_path / "dict"
    for cls, gloss, seed, frames in (("signs", "HAUS", 1, 9), ("fa", "A", 2, 5), ("num", "5", 3, 7)):
        (root / cls).mkdir(parents=True, exist_ok=True)
        (root / cls / f"{gloss}.bvh").write_text(synthetic_bvh(seed=seed, frames=frames)[0])
    return root


def test_listing_index_and_lazy_clips(tmp_path: Path) -> None:
    root = _folder(tmp_path)
    d = load_bvh_folder(root)
    assert [str(g) for g in d.glosses()] == ["fa:A", "num:5", "HAUS"]
    assert d.nominal(GlossRef("signs", "HAUS")).frames == 9 and d.entry(GlossRef("fa", "A")).fps == 30.0
    assert isinstance(d.meta["bvh_format"], BvhFormat) and d.meta["bvh_format"].unit == 0.01
    (root / "num" / "5.bvh").write_text("broken")  # clips are read only when asked for
    clip = d.clip(GlossRef("signs", "HAUS"))
    assert clip.skeleton is d.skeleton and clip.frames == 9
    ref = synthetic_bvh(seed=1, frames=9)[1]
    np.testing.assert_allclose(clip.world()[1], ref, atol=1e-7)
    with pytest.raises(DictionaryError, match="5.bvh"):
        d.clip(GlossRef("num", "5"))
    with pytest.raises(KeyError):
        d.clip(GlossRef("signs", "../fa/A"))


def test_load_dictionary_dispatches_to_bvh_folder(tmp_path: Path) -> None:
    d = load_dictionary(_folder(tmp_path))
    assert len(d) == 3 and d.meta["format"] == "bvh-folder"


@pytest.mark.parametrize("kind", ["csv", "json-list", "json-object"])
def test_mapping_files(tmp_path: Path, kind: str) -> None:
    root = _folder(tmp_path)
    (root / "extra").mkdir()
    (root / "extra" / "take_07.bvh").write_text(synthetic_bvh(seed=9, frames=4)[0])
    if kind == "csv":
        mapping = tmp_path / "map.csv"
        mapping.write_text("gloss,class,file\nHALLO,,extra/take_07.bvh\nA,fa,fa/A.bvh\n")
    elif kind == "json-list":
        mapping = tmp_path / "map.json"
        mapping.write_text(
            json.dumps(
                [
                    {"gloss": "HALLO", "file": "extra/take_07.bvh"},
                    {"gloss": "A", "class": "fa", "file": "fa/A.bvh"},
                ]
            )
        )
    else:
        mapping = tmp_path / "map.json"
        mapping.write_text(json.dumps({"HALLO": "extra/take_07.bvh", "fa:A": "fa/A.bvh"}))
    d = load_bvh_folder(root, mapping=mapping)
    assert [str(g) for g in d.glosses()] == ["fa:A", "HALLO"]
    assert d.clip(GlossRef("signs", "HALLO")).frames == 4


def test_mapping_cannot_leave_the_folder(tmp_path: Path) -> None:
    root = _folder(tmp_path)
    (tmp_path / "secret.bvh").write_text(synthetic_bvh()[0])
    mapping = tmp_path / "map.csv"
    mapping.write_text("gloss,file\nX,../secret.bvh\n")
    with pytest.raises(DictionaryError, match=r"line 2: file '../secret.bvh' is outside"):
        load_bvh_folder(root, mapping=mapping)
    mapping.write_text("gloss,file\nX,signs/NOPE.bvh\n")
    with pytest.raises(DictionaryError, match="does not exist"):
        load_bvh_folder(root, mapping=mapping)
    mapping.write_text("name,path\nX,a.bvh\n")
    with pytest.raises(DictionaryError, match="needs columns gloss, file"):
        load_bvh_folder(root, mapping=mapping)


def test_bad_folders(tmp_path: Path) -> None:
    with pytest.raises(DictionaryError, match="not a folder"):
        load_bvh_folder(tmp_path / "missing")
    (tmp_path / "empty").mkdir()
    with pytest.raises(DictionaryError, match="no BVH files"):
        load_bvh_folder(tmp_path / "empty")
    bad = tmp_path / "bad" / "signs"
    bad.mkdir(parents=True)
    (bad / "X.bvh").write_text("HIERARCHY\nROOT A\n{\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0\n")
    with pytest.raises(DictionaryError, match="X.bvh"):
        load_bvh_folder(tmp_path / "bad")


def test_upstream_dictionary(shared_dir: Path) -> None:
    d = load_dictionary(shared_dir / "reference" / "upstream" / "dictionary")
    assert len(d) == 100
    assert {g.cls for g in d.glosses()} == {"fa", "gest", "num", "num-ord", "signs"}
    assert d.nominal(GlossRef("signs", "INDEX")).frames == 49
    assert d.nominal(GlossRef("gest", "PAUSENPOSITION")).frames == 31
    assert d.nominal(GlossRef("signs", "HAUS")).fps == 60.0
    assert d.meta["bvh_format"].profile == "upstream-avasag" and d.skeleton.has_role("rightHand")
    assert GlossRef("signs", "../../etc/passwd") not in d
    clip = d.clip(GlossRef("signs", "NICHT"))
    assert clip.frames == 61 and clip.skeleton is d.skeleton
