"""Realisation time: the shared reference cases, a 42-row and a 1000-row MMS, in-process and as a whole
CLI process (`mms-player realize`), with the ratio to upstream's times (reference README).

    .venv/bin/python bench/bench_realize.py [SHARED_DIR]
    .venv/bin/python bench/bench_realize.py --edit

In-process figures are the best of several runs after one warm-up (clips loaded and cached);
"plan+realize" includes reading and planning the MMS. Whole-process figures are wall-clock of one
`mms-player realize FILE -o OUT.glb` (Python start, imports, dictionary, writing the GLB).
`--edit`: realising again after an edit of one row's hand relocation (a new value every time, as a
slider does), from scratch, with the row cache (converter/realize/rowcache.py) and with the row cache
and the pieces (converter/realize/pieces.py), as a server's compute worker keeps them; and the GLB.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.shared import shared_dir  # noqa: E402
from converter.dictionary import load_dictionary  # noqa: E402
from converter.dictionary.load import DEMO_DICTIONARY  # noqa: E402
from converter.pipeline import check  # noqa: E402
from converter.realize import realize  # noqa: E402
from converter.timeline.planner import PlanOptions  # noqa: E402

# Upstream's whole-process seconds (reference/upstream/README.md, 2-core VM, no render).
UPSTREAM_S = {"HandReloc-INDEX-X9": 3.6, "Duration-INDEX-X6": 7.1, "HandRot-INDEX-X14": 7.9,
              "Numbers-0-19": 48.9, "FingerAlphabet": 119.0}


def synthetic_mms(rows: int, glosses: list[str], seed: int = 0) -> str:
    """An MMS of `rows` rows cycling through `glosses`, some with inflections (relative timing)."""
    rng = np.random.default_rng(seed)
    head = ("maingloss,duration,transition,domhandrelocx,domhandrelocy,domhandrelocz,domhandrelocax,"
            "domhandrelocay,domhandrelocaz,domhandrelocsx,domhandrelocsy,domhandrelocsz,headrotx,headroty,"
            "headrotz")
    lines = [head]
    for k in range(rows):
        g = glosses[k % len(glosses)]
        dur = f"{rng.uniform(0.5, 1.0):.3f}"
        tr = f"{rng.uniform(0.15, 0.4):.3f}"
        hand = ",".join(["0", f"{rng.uniform(-5, 5):.1f}", "0", "0", "0", "0", "1", "1", "1"]) \
            if k % 4 == 0 else ",,,,,,,,"
        head_rot = f"0,{rng.uniform(-0.3, 0.3):.2f},0" if k % 5 == 0 else ",,"
        lines.append(f"{g},{dur},{tr},{hand},{head_rot}")
    return "\n".join(lines) + "\n"


def best_of(fn, repeats: int = 5) -> tuple[float, float]:
    """Best wall-clock and best CPU time (process_time: unaffected by other processes on a busy box)."""
    fn()
    wall, cpu = [], []
    for _ in range(repeats):
        t, c = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
    return min(wall), min(cpu)


def whole_process(mms: Path, dictionary: Path | None, mode: str = "auto") -> float:
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [str(ROOT / ".venv" / "bin" / "mms-player"), "realize", str(mms), "-o", f"{tmp}/out.glb"]
        if mode != "auto":
            cmd.append(f"--{mode}")
        if dictionary is not None:
            cmd += ["--dictionary", str(dictionary)]
        t = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        return time.perf_counter() - t


def main() -> None:
    shared = shared_dir(sys.argv[1] if len(sys.argv) > 1 else None)
    ref = shared / "reference" / "upstream"
    examples = shared / "mms-examples"
    demo = load_dictionary(DEMO_DICTIONARY)  # the authored demo (the stack has glosses with spaces)
    refd = load_dictionary(ref / "dictionary")
    work = Path(tempfile.mkdtemp())
    signs = [str(g) for g in demo.glosses() if g.cls == "signs"][:12]
    (work / "rows-42.mms.csv").write_text(synthetic_mms(42, signs))
    (work / "rows-250.mms.csv").write_text(synthetic_mms(250, signs))
    (work / "rows-1000.mms.csv").write_text(synthetic_mms(1000, signs))
    # The reference cases carry upstream's own timings: pipeline (in-process) and whole process.
    cases, upstream = [], {}
    for tl in sorted((ref / "cases").glob("*.timeline.json")):
        info = json.loads(tl.read_text())
        name = info["case"]
        upstream[f"case {name}"] = (info["timings_s"]["pipeline_s"], info["timings_s"]["process_to_end_s"])
        mode = "relative" if "--use-relative-time" in info.get("flags", []) else "absolute"
        cases.append((f"case {name}", ref / "cases" / f"{name}.mms.csv", refd, ref / "dictionary", mode))
    for name, secs in UPSTREAM_S.items():
        upstream[name] = (None, secs)
        cases.append((name, examples / f"{name}.mms.csv", refd, ref / "dictionary", "auto"))
    cases += [("rows-42 (demo)", work / "rows-42.mms.csv", demo, None, "auto"),
              ("rows-250 (demo)", work / "rows-250.mms.csv", demo, None, "auto"),
              ("rows-1000 (demo)", work / "rows-1000.mms.csv", demo, None, "auto")]
    print(f"{'case':38} {'rows':>4} {'frames':>6} {'realize ms':>10} {'(cpu ms)':>8} {'ms/row':>6} "
          f"{'plan+realize ms':>15} {'upstream pipeline s':>19} {'process s':>9} {'upstream s':>10} "
          f"{'speed-up':>8}")
    for name, path, dictionary, folder, mode in cases:
        options = PlanOptions(mode=mode)
        result = check(path, dictionary, options)
        plan = result.plan
        frames = realize(plan, dictionary).motion.frames
        rows = len({r.row for r in plan.rows})
        t_real, c_real = best_of(lambda plan=plan, d=dictionary: realize(plan, d))
        t_all, _ = best_of(lambda p=path, d=dictionary, o=options: realize(check(p, d, o).plan, d))
        t_proc = whole_process(path, folder, mode)
        pipe, up = upstream.get(name, (None, None))
        ratio = f"{up / t_proc:8.0f}x" if up else f"{'-':>9}"
        pipe_text = f"{pipe:.2f} ({pipe / t_all:.0f}x)" if pipe else "-"
        print(f"{name:38} {rows:4d} {frames:6d} {t_real * 1e3:10.1f} {c_real * 1e3:8.1f} "
              f"{t_real * 1e3 / rows:6.2f} {t_all * 1e3:15.1f} {pipe_text:>19} "
              f"{t_proc:9.2f} "
              f"{f'{up:.2f}' if up else '-':>10} {ratio}")
    print("upstream pipeline = its in-process run (reference case timelines), vs our read+plan+realize;")
    print("upstream s = its whole process incl. Blender start (2-core VM); speed-up = upstream / our process")
    print(f"load average while measuring: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")


def edit_figures(edits: int = 15) -> None:
    """Medians over `edits` edits (after two to warm up) of realise after an edit of row 2."""
    import statistics

    sys.path.insert(0, str(ROOT / "tests"))
    from test_realize_pieces import edited

    from converter.avatar import load_avatar_skeleton
    from converter.gltf import glb
    from converter.realize.pieces import PieceCache
    from converter.realize.rowcache import RowCache
    from converter.writers.glb import build_document

    demo = load_dictionary(DEMO_DICTIONARY)
    signs = [str(g) for g in demo.glosses() if g.cls == "signs"][:12]
    examples = ROOT / "web" / "public" / "examples"
    cases = [("FingerAlphabet", (examples / "FingerAlphabet.mms.csv").read_text(encoding="utf-8")),
             ("HandReloc-INDEX-X9", (examples / "HandReloc-INDEX-X9.mms.csv").read_text(encoding="utf-8")),
             ("rows-250 (synthetic)", synthetic_mms(250, signs))]
    print(f"{'case (demo dictionary), row 2 edited':38} {'frames':>6} {'from scratch':>14} "
          f"{'row cache':>14} {'+ pieces':>14}   ms wall (cpu), medians")
    for name, text in cases:
        plans = [check(edited(text, 2, 0.5 + 0.25 * k), demo).plan for k in range(edits + 2)]
        rows, pieces, rows_only = RowCache(), PieceCache(), RowCache()
        figures: dict[str, tuple[list[float], list[float]]] = {}
        ways = (("full", {}), ("rows", {"cache": rows_only}), ("pieces", {"cache": rows, "pieces": pieces}))
        for k, plan in enumerate(plans):
            for label, kept in ways:
                t, c = time.perf_counter(), time.process_time()
                result = realize(plan, demo, **kept)
                if k >= 2:
                    wall, cpu = figures.setdefault(label, ([], []))
                    wall.append((time.perf_counter() - t) * 1e3)
                    cpu.append((time.process_time() - c) * 1e3)
        cells = [f"{statistics.median(figures[k][0]):6.1f} ({statistics.median(figures[k][1]):5.1f})"
                 for k in ("full", "rows", "pieces")]
        print(f"{name:38} {result.motion.frames:6d} {cells[0]:>14} {cells[1]:>14} {cells[2]:>14}")
        if name == "FingerAlphabet":
            avatar = load_avatar_skeleton()
            times = []
            for _ in range(9):
                t = time.perf_counter()
                size = len(glb(build_document(result.motion, avatar)))
                times.append((time.perf_counter() - t) * 1e3)
            glb_line = (f"GLB of FingerAlphabet ({size} bytes): {statistics.median(times):.1f} ms wall,"
                        " median of 9")
    print(glb_line)
    print(f"load average while measuring: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")


if __name__ == "__main__":
    if "--edit" in sys.argv:
        edit_figures()
    else:
        main()
