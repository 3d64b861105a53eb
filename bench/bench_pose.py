"""The recorded DGS finger alphabet: import speed, fidelity to its landmarks, plausibility.

    .venv/bin/python bench/bench_pose.py [--repeat 3]   (--repeat 0: no speed runs, the measures only)

Needs the spoken-to-signed 0.4.0 wheel (cached, or pip-downloaded once). Prints:
- import speed: reading the 30 `.pose` files from the wheel and solving them (one batch), and the
  whole `build-fingerspelling` (read, solve, check, write), best and median of --repeat runs;
- fidelity per letter, measured from the landmarks and the committed clips' own joints
  (converter/pose/fidelity.py): hand-joint error / hand size after a 2D similarity (median and mean
  over the frames), finger-segment 2D direction error, wrist vs shoulders; the same measure for the
  demo's synthetic letter and for the worst wrong recorded letter, for scale;
- plausibility: joint-range problems, the arms' measures of converter/realize/plausibility.py (elbow
  behind the back plane, joint limits, swivel jumps), finger angular speed, the closest handshape pairs.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
import zipfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from converter.avatar import load_avatar_skeleton  # noqa: E402
from converter.dictionary import load_dictionary  # noqa: E402
from converter.dictionary.demo.checks import clip_problems  # noqa: E402
from converter.dictionary.fingerspelling import build_fingerspelling, lexicon_rows, wheel_path  # noqa: E402
from converter.dictionary.load import DEMO_DICTIONARY, FINGERSPELLING_GSG  # noqa: E402
from converter.gloss import GlossRef  # noqa: E402
from converter.pose.fidelity import (  # noqa: E402
    clip_fidelity,
    finger_angular_speed,
    handshape,
    handshape_distance,
    segment_reference,
)
from converter.pose.format import parse_pose  # noqa: E402
from converter.pose.solve import solve_poses  # noqa: E402
from converter.realize.plausibility import measure  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="speed runs (0: only the clips' measures)")
    args = ap.parse_args()
    wheel = wheel_path()
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f} "
          "(shared with other jobs)")
    # -- speed ------------------------------------------------------------------------------------
    sk = load_avatar_skeleton()
    with zipfile.ZipFile(wheel) as z:
        members = [z.read("spoken_to_signed/assets/fingerspelling_lexicon/" + r["path"])
                   for r in lexicon_rows(z, "gsg")]
    solve, build = [], []
    for _ in range(args.repeat):
        t = time.perf_counter()
        poses = [parse_pose(m, f"letter{k}.pose") for k, m in enumerate(members)]
        solve_poses(poses, sk)
        solve.append(time.perf_counter() - t)
        with tempfile.TemporaryDirectory() as tmp:
            t = time.perf_counter()
            build_fingerspelling("gsg", Path(tmp) / "fs", wheel=wheel)
            build.append(time.perf_counter() - t)
    if args.repeat > 0:
        frames = sum(p.frames for p in poses)
        print(f"import speed, 30 letters ({frames} frames at 30 fps): read + solve best {min(solve):.2f} s "
              f"(median {statistics.median(solve):.2f} s); build-fingerspelling best {min(build):.2f} s "
              f"(median {statistics.median(build):.2f} s)")
    # -- fidelity ---------------------------------------------------------------------------------
    letters, demo = load_dictionary(FINGERSPELLING_GSG), load_dictionary(DEMO_DICTIONARY)
    with zipfile.ZipFile(wheel) as z:
        rec = {e.gloss: parse_pose(z.read(e.source.file), e.source.file) for e in letters.entries()}
    ref = segment_reference(list(rec.values()))
    print(f"\n{'letter':<7} {'hand med':>8} {'mean':>6} {'dir med':>7} {'wrist med':>9} {'max':>5}"
          f" {'demo A..':>8} {'wrong':>6}")
    hand, mean, dirs, wrist, wrist_max, synth, wrong = [], [], [], [], [], [], []
    for g, pose in rec.items():
        f = clip_fidelity(letters.clip(g), pose, ref)
        hand.append(float(np.median(f.hand_error)))
        mean.append(float(f.hand_error.mean()))
        dirs.append(f.direction_error)
        wrist.append(float(np.median(f.wrist_error)))
        wrist_max.append(float(f.wrist_error.max()))
        synth.append(float(np.median(clip_fidelity(demo.clip(g), pose, ref).hand_error)))
        others = [float(np.median(clip_fidelity(letters.clip(o), pose, ref).hand_error))
                  for o in rec if o != g]
        wrong.append(min(others))
        print(f"{str(g):<7} {hand[-1]:8.3f} {mean[-1]:6.3f} {np.median(f.direction_error):7.1f}"
              f" {wrist[-1]:9.3f} {wrist_max[-1]:5.2f} {synth[-1]:8.3f} {wrong[-1]:6.3f}")
    d = np.concatenate(dirs)
    print(f"\nhand-joint error / hand size (median over frames): median over letters {np.median(hand):.3f}, "
          f"worst {max(hand):.3f} ({str(list(rec)[int(np.argmax(hand))])}); mean over frames: median "
          f"{np.median(mean):.3f}, worst {max(mean):.3f}")
    print(f"finger-segment 2D directions: median {np.median(d):.1f} deg, 90th percentile "
          f"{np.quantile(d, 0.9):.1f} deg ({d.size} segment-frames not foreshortened)")
    print(f"wrist vs shoulders (shoulder widths): median over letters {np.median(wrist):.3f}, worst letter "
          f"{max(wrist):.3f}; worst single frame {max(wrist_max):.3f}")
    print(f"demo's synthetic letter against each recording: median {np.median(synth):.3f} "
          f"(fa:A {synth[list(rec).index(GlossRef('fa', 'A'))]:.3f}); nearest wrong recorded letter: "
          f"median {np.median(wrong):.3f}")
    # -- plausibility -----------------------------------------------------------------------------
    problems = {str(g): [p for p in clip_problems(letters.clip(g)) if "wrist moves" not in p] for g in rec}
    problems = {k: v for k, v in problems.items() if v}
    speed = np.concatenate([finger_angular_speed(letters.clip(g)).ravel() for g in rec])
    print(f"\njoint-range problems: {problems or 'none'}")
    arms = {str(g): measure(letters.clip(g)) for g in rec}
    counts = {k: sum(getattr(r, k) for r in arms.values())
              for k in ("elbow_behind", "joint_limits", "swivel_jumps")}
    deepest = max(arms, key=lambda k: arms[k].elbow_depth)
    arm_frames = sum(r.frames for r in arms.values())
    print(f"arms (converter/realize/plausibility.py, {arm_frames} frames at 60 fps): "
          f"elbow > 3 cm behind the back plane {counts['elbow_behind']} frames, beyond a joint range "
          f"{counts['joint_limits']}, swivel jumps {counts['swivel_jumps']}; deepest elbow "
          f"{100 * arms[deepest].elbow_depth:.1f} cm behind the plane ({deepest})")
    print(f"finger joint angular speed: max {speed.max():.1f} rad/s ({np.degrees(speed.max()):.0f} deg/s), "
          f"95th percentile {np.quantile(speed, 0.95):.1f} rad/s, median {np.median(speed):.1f} rad/s")
    shapes = {str(g): handshape(letters.clip(g)) for g in rec}
    keys = list(shapes)
    pairs = sorted((handshape_distance(shapes[a], shapes[b]), a, b) for i, a in enumerate(keys)
                   for b in keys[i + 1:])
    print("closest handshape pairs (RMS finger-joint angle, deg): "
          + ", ".join(f"{a}-{b} {x:.1f}" for x, a, b in pairs[:6]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
