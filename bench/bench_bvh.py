"""Figures for the BVH stack: load times, round-trip errors, retargeting speed and accuracy.

.venv/bin/python bench/bench_bvh.py [path/to/upstream]   (default: ../shared/reference/upstream)
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from converter.bvh import read_bvh, write_bvh
from converter.dictionary.bvh_folder import load_bvh_folder
from converter.motion import Motion
from converter.retarget import retarget
from converter.skeleton import Skeleton

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    up = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT.parent / "shared" / "reference" / "upstream"
    files = sorted((up / "dictionary").glob("*/*.bvh"))
    cases = sorted((up / "cases").glob("*.bvh"))
    if not files:
        sys.exit(f"no BVH files under {up}/dictionary")
    read_bvh(files[0])  # imports and caches warm
    t = time.perf_counter()
    clips = [read_bvh(f) for f in files]
    t_read = time.perf_counter() - t
    frames = sum(c.motion.frames for c in clips)
    print(f"read_bvh: {len(files)} files, {frames} frames in {t_read * 1000:.0f} ms")

    t = time.perf_counter()
    d = load_bvh_folder(up / "dictionary")
    t_index = time.perf_counter() - t
    t = time.perf_counter()
    for g in d.glosses():
        d.clip(g)
    t_clips = time.perf_counter() - t
    print(
        f"load_bvh_folder: index of {len(d)} in {t_index * 1000:.0f} ms, all clips in {t_clips * 1000:.0f} ms"
    )

    worst, t_write = 0.0, 0.0
    for f in files + cases:
        c = read_bvh(f)
        t = time.perf_counter()
        text = write_bvh(c.motion, c.format)
        t_write += time.perf_counter() - t
        again = read_bvh(text)
        worst = max(worst, float(np.abs(again.motion.world()[1] - c.motion.world()[1]).max()))
    print(
        f"round trip BVH -> clip -> BVH ({len(files) + len(cases)} files): "
        f"max joint error {worst * 1000:.2e} mm, "
        f"writing {t_write * 1000:.0f} ms"
    )

    avatar = Skeleton.load(ROOT / "assets" / "avatar" / "skeleton.json")
    src = clips[0].skeleton
    rng = np.random.default_rng(0)
    T = 600
    rot = src.rest_pose(T)
    idx = [src.index(j) for j in src.roles.values()]
    rot[:, idx] = (
        Rotation.from_rotvec(rng.normal(scale=0.5, size=(T * len(idx), 3))).as_quat().reshape(T, -1, 4)
    )
    m = Motion(src, 60.0, rot, np.tile(src.offsets[0], (T, 1)), np.zeros((T, 52)))
    t = time.perf_counter()
    there = retarget(m, avatar)
    t_rt = time.perf_counter() - t
    back = retarget(there, src)
    _, p1 = m.world()
    _, p2 = back.world()
    d1 = p1[:, 1:] - p1[:, src.parents[1:]]
    d2 = p2[:, 1:] - p2[:, src.parents[1:]]
    cos = (d1 * d2).sum(-1) / np.linalg.norm(d1, axis=-1) / np.linalg.norm(d2, axis=-1)
    err = np.degrees(np.arccos(np.clip(cos, -1, 1))).max()
    print(
        f"retarget upstream -> avatar: {T} frames in {t_rt * 1000:.0f} ms; "
        f"round trip max bone direction error {err:.2e} deg"
    )


if __name__ == "__main__":
    main()
