"""glTF/GLB and VRM Animation clips as dictionary sources: a Mixamo-named GLB (scaled
armature, arbitrary rests) and a .vrma (roles from its humanoid extension) import and play."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from converter.dictionary import load_dictionary
from converter.gltf import gltf_text, pack, read_gltf
from converter.importers import find_importer, import_gltf
from converter.importers.gltf_clips import clips_from_gltf
from converter.importers.gltf_nodes import GltfError
from converter.pipeline import check
from converter.realize import realize
from converter.timeline.planner import PlanOptions
from converter.writers import write_motion
from tests.gltf_build import build_humanoid, glb_bytes, mixamo_name, vroid_name, world_positions
from tests.gltf_validator import problems, validate


def _mixamo(path: Path, **anims) -> Path:
    doc = build_humanoid(mixamo_name, root_scale=0.01, rest_seed=7,
                         animations=anims or {"wave": {"frames": 7, "seed": 1}})
    path.write_bytes(glb_bytes(doc))
    return path


def _vrma(path: Path) -> Path:
    doc = build_humanoid(vroid_name, extension="VRMC_vrm_animation",
                         animations={"nod": {"frames": 9, "seed": 2, "interpolation": "CUBICSPLINE"}})
    path.write_bytes(glb_bytes(doc))
    return path


@pytest.mark.parametrize("kind", ["mixamo", "vrma"])
def test_clip_joints_match_the_files_own_node_transforms(tmp_path, kind):
    f = _mixamo(tmp_path / "WAVE.glb") if kind == "mixamo" else _vrma(tmp_path / "NOD.vrma")
    assert problems(validate(f)) == []  # the test's own files are valid glTF too
    (clip,) = clips_from_gltf(f)
    sk = clip.motion.skeleton
    assert sk.roles["rightHand"] in (mixamo_name("rightHand"), vroid_name("rightHand"))
    assert sk.name == ("mixamo" if kind == "mixamo" else "VRMC_vrm_animation")
    doc = read_gltf(f)
    _, p = clip.motion.world()
    for key in range(clip.motion.frames):
        want = world_positions(doc, 0, key)
        # the hips' translation is carried by the root: the armature node above them moves instead
        got = {n: p[key, sk.index(n)] for n in sk.roles.values()}
        err = max(np.abs(got[n] - want[n]).max() for n in got)
        assert err <= 1e-4, (kind, key, err)
    assert np.abs(p - p[:1]).max() > 0.05  # it moves


def test_several_animations_are_several_glosses_and_play(tmp_path):
    root = tmp_path / "clips"
    (root / "signs").mkdir(parents=True)
    _mixamo(root / "signs" / "GREET.glb", HALLO={"frames": 7, "seed": 3}, TSCHUESS={"frames": 5, "seed": 4})
    _vrma(root / "signs" / "NOD.vrma")
    assert find_importer(root) is import_gltf
    out = tmp_path / "dict"
    res = subprocess.run([sys.executable, "-m", "mms_player.cli", "dictionary", "import", str(root), "-o",
                          str(out)], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    d = load_dictionary(out)
    assert sorted(str(g) for g in d.glosses()) == ["HALLO", "NOD", "TSCHUESS"]
    result = check(b"maingloss,duration,transition\nHALLO,0.3,0.1\nNOD,0.3,0.1\nTSCHUESS,100%,0.1\n", d,
                   PlanOptions(mode="relative"))
    assert result.ok, [str(e) for e in result.errors]
    motion = realize(result.plan, d).motion
    glb = tmp_path / "out.glb"
    glb.write_bytes(write_motion(motion, "glb"))
    assert problems(validate(glb)) == []
    hand = d.skeleton.role_index("rightHand")
    _, p = motion.world()
    assert np.isfinite(p).all() and np.ptp(p[:, hand], axis=0).max() > 0.02


def test_glb_without_animations_is_a_clear_error(tmp_path):
    f = tmp_path / "STILL.glb"
    f.write_bytes(glb_bytes(build_humanoid(mixamo_name)))
    with pytest.raises(GltfError, match=r"STILL\.glb: the glTF has no animations"):
        clips_from_gltf(f)
    res = subprocess.run([sys.executable, "-m", "mms_player.cli", "dictionary", "import", str(f), "-o",
                          str(tmp_path / "o")], capture_output=True, text=True, timeout=300)
    assert res.returncode == 2 and "STILL.glb" in res.stderr and "no animations" in res.stderr
    assert "Traceback" not in res.stderr


def test_not_a_gltf_is_a_clear_error(tmp_path):
    f = tmp_path / "BROKEN.glb"
    f.write_bytes(b"this is not a GLB at all")
    with pytest.raises(GltfError, match=r"BROKEN\.glb: not a"):
        clips_from_gltf(f)


@pytest.mark.parametrize(("spoil", "message"), [
    (lambda a: a["channels"][0].update(sampler=99), "a channel names sampler 99, which does not exist"),
    (lambda a: a["samplers"][0].update(output=999), "accessor 999 does not exist"),
    (lambda a: a.update(channels=[1, 2]), "its channels are not a list of objects"),
])
def test_a_broken_animation_is_a_clear_error(tmp_path, spoil, message):
    doc = build_humanoid(mixamo_name, animations={"a": {"frames": 4, "seed": 9}})
    spoil(doc.json["animations"][0])
    f = tmp_path / "BAD.glb"
    f.write_bytes(glb_bytes(doc))
    with pytest.raises(GltfError, match=r"BAD\.glb, animation a: " + message):
        clips_from_gltf(f)


def test_a_folder_mixing_kinds_is_refused(tmp_path):
    from converter.dictionary.store import DictionaryError

    _mixamo(tmp_path / "WAVE.glb")
    (tmp_path / "INDEX.bvh").write_text("HIERARCHY\n")
    with pytest.raises(DictionaryError, match="holds gltf and bvh clips"):
        find_importer(tmp_path)


def test_text_gltf_with_a_bin_file_or_data_uri(tmp_path):
    for name in ("SEP.gltf", "URI.gltf"):
        doc = build_humanoid(mixamo_name, animations={"a": {"frames": 4, "seed": 9}})
        if name == "SEP.gltf":  # the buffer in a .bin file beside it
            js, blob = pack(doc)
            js["buffers"][0]["uri"] = "SEP.bin"
            (tmp_path / "SEP.bin").write_bytes(blob)
            (tmp_path / name).write_text(json.dumps(js))
        else:
            (tmp_path / name).write_bytes(gltf_text(doc))
        (clip,) = clips_from_gltf(tmp_path / name)
        assert clip.name == name[:-5] and clip.motion.frames == 4
