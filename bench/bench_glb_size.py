"""Size of the animation GLB (without the avatar) per 10 s of signing, on the demo dictionary.

    .venv/bin/python bench/bench_glb_size.py [SHARED_DIR]
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.shared import shared_dir  # noqa: E402
from converter.avatar import load_avatar_skeleton  # noqa: E402
from converter.dictionary import load_dictionary  # noqa: E402
from converter.gltf import read_glb  # noqa: E402
from converter.pipeline import check  # noqa: E402
from converter.realize import realize  # noqa: E402
from converter.timeline.planner import PlanOptions  # noqa: E402
from converter.writers import write_motion  # noqa: E402

CASES = ("FingerAlphabet", "Numbers-0-19", "HandReloc-INDEX-X9", "TorsoRot-HandReloc-INDEX-X6",
         "SimultaneousGlosses")


def main() -> None:
    shared = shared_dir(sys.argv[1] if len(sys.argv) > 1 else None)
    dictionary = load_dictionary()
    avatar = load_avatar_skeleton()
    print(f"{'case':30} {'seconds':>7} {'channels':>8} {'GLB bytes':>10} {'KB / 10 s':>9} "
          f"{'glTF KB / 10 s':>14}")
    total_bytes = total_s = 0.0
    for name in CASES:
        result = check(shared / "mms-examples" / f"{name}.mms.csv", dictionary, PlanOptions())
        motion = realize(result.plan, dictionary).motion
        glb = write_motion(motion, "glb", avatar_skeleton=avatar)
        gltf = write_motion(motion, "gltf", avatar_skeleton=avatar)
        channels = len(read_glb(glb).json["animations"][0]["channels"])
        per10 = len(glb) / motion.duration * 10 / 1024
        print(f"{name:30} {motion.duration:7.2f} {channels:8d} {len(glb):10d} {per10:9.1f} "
              f"{len(gltf) / motion.duration * 10 / 1024:14.1f}")
        total_bytes += len(glb)
        total_s += motion.duration
    print(f"{'all':30} {total_s:7.2f} {'':8} {int(total_bytes):10d} {total_bytes / total_s * 10 / 1024:9.1f}")


if __name__ == "__main__":
    main()
