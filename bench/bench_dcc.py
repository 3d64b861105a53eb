"""Figures for the DCC paths: FBX/.blend export, .blend dictionary import (Blender), glTF clip import.

.venv/bin/python bench/bench_dcc.py [N]   (N demo glosses as .blend / .glb files, default 20)
Needs the [blender] extra (or MMS_BPY_PYTHON) for the Blender parts; they are skipped without it.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

from converter.blender import blender_available
from converter.dictionary import load_dictionary
from converter.importers import import_blend, import_gltf
from converter.pipeline import check
from converter.realize import realize
from converter.timeline.planner import PlanOptions
from converter.writers import write_motion

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 20
    demo = load_dictionary()
    glosses = demo.glosses()[:n]
    with tempfile.TemporaryDirectory(prefix="bench-dcc-") as tmp:
        work = Path(tmp)
        gl_dir = work / "gltf"
        t = time.perf_counter()
        for g in glosses:
            (gl_dir / g.cls).mkdir(parents=True, exist_ok=True)
            (gl_dir / g.cls / f"{g.name}.glb").write_bytes(write_motion(demo.clip(g), "glb"))
        t_write = time.perf_counter() - t
        t = time.perf_counter()
        imported = import_gltf(gl_dir)
        t_gltf = time.perf_counter() - t
        frames = sum(c.motion.frames for c in imported.clips)
        print(f"glTF clips: {len(imported.clips)} GLB files ({frames} frames) written in {t_write:.2f} s, "
              f"imported in {t_gltf:.2f} s ({t_gltf / len(imported.clips) * 1000:.0f} ms per file)")
        if not blender_available():
            print("Blender parts skipped: install the [blender] extra")
            return
        from converter.writers.blender_files import write_blender_file

        rows = "\n".join(f"{g},0.6,0.2" for g in glosses)
        mms = f"maingloss,duration,transition\n{rows}\n".encode()
        plan = check(mms, demo, PlanOptions(mode="relative")).plan
        motion = realize(plan, demo).motion
        for suffix in (".fbx", ".blend"):
            t = time.perf_counter()
            out = write_blender_file(motion, work / f"s{suffix}")
            dt = time.perf_counter() - t
            print(f"realize -> {suffix}: {motion.frames} frames x {motion.skeleton.joint_count} bones in "
                  f"{dt:.2f} s (Blender start included), {out.stat().st_size / 1e6:.1f} MB")
        bl_dir = work / "blend"
        t = time.perf_counter()
        for g in glosses:
            (bl_dir / g.cls / "trimmed").mkdir(parents=True, exist_ok=True)
            write_blender_file(demo.clip(g), bl_dir / g.cls / "trimmed" / f"{g.name}.blend")
        t_make = time.perf_counter() - t
        t = time.perf_counter()
        imported = import_blend(bl_dir)
        t_blend = time.perf_counter() - t
        print(f".blend dictionary: {len(imported.clips)} files made in {t_make:.1f} s (one Blender each), "
              f"imported in {t_blend:.2f} s by one Blender process "
              f"({t_blend / len(imported.clips) * 1000:.0f} ms per file, start included)")


if __name__ == "__main__":
    main()
