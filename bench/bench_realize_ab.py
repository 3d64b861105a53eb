"""Realisation time of two (or more) source trees, measured interleaved, for a busy machine.

    .venv/bin/python bench/bench_realize_ab.py CASE REPEATS ROUNDS TREE [TREE ...] [--shared DIR]

(without arguments: FingerAlphabet, 5 repeats, 2 rounds, this tree)

CASE is an upstream example name (realised on the reference BVH dictionary) or `rows-1000` (the
synthetic 1000-row MMS of bench_realize.py on the tree's own demo dictionary). Each round starts one
fresh process per tree (its own `converter` first on the path), which realises the case once to
warm up and then REPEATS times; the figure is the best CPU time (process_time) over all rounds. On a
shared 2-core box the absolute figures vary with the load by 2-3x; the trees are measured under the
same load, so their ratios hold (compare against a checkout of the commit before a change, e.g.
`git worktree add --detach /tmp/before <commit>`).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CHILD = r"""
import sys, time
sys.path.insert(0, sys.argv[1]); sys.path.insert(0, sys.argv[1] + "/bench")
from pathlib import Path
from converter.dictionary import load_dictionary
try:  # converter.pipeline from issue 11 on; older trees planned in converter.mms
    from converter.pipeline import check
except ImportError:
    from converter.mms import check
from converter.realize import realize
from converter.timeline.planner import PlanOptions
name, shared = sys.argv[2], Path(sys.argv[4])
if name == "rows-1000":
    import bench_realize as B
    d = load_dictionary(sys.argv[1] + "/assets/dictionary/demo")
    signs = [str(g) for g in d.glosses() if g.cls == "signs"][:12]
    plan = check(B.synthetic_mms(1000, signs).encode(), d, PlanOptions()).plan
else:
    d = load_dictionary(shared / "reference" / "upstream" / "dictionary")
    plan = check(shared / "mms-examples" / f"{name}.mms.csv", d, PlanOptions()).plan
realize(plan, d)
best = 1e9
for _ in range(int(sys.argv[3])):
    c = time.process_time(); realize(plan, d); best = min(best, time.process_time() - c)
print(best)
"""


def main() -> None:
    args = sys.argv[1:]
    given = None
    if "--shared" in args:
        k = args.index("--shared")
        given = args[k + 1]
        del args[k : k + 2]
    sys.path.insert(0, str(ROOT))
    from bench.shared import shared_dir

    shared = str(shared_dir(given))
    if len(args) < 4:  # no trees given (e.g. `make bench`): this tree alone, FingerAlphabet
        args = ["FingerAlphabet", "5", "2", str(ROOT)]
    name, repeats, rounds, trees = args[0], args[1], int(args[2]), args[3:]
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
    best = dict.fromkeys(trees, float("inf"))
    for _ in range(rounds):
        for tree in trees:
            out = subprocess.run([sys.executable, "-c", CHILD, tree, name, repeats, shared],
                                 capture_output=True, text=True, env=env, check=True)
            best[tree] = min(best[tree], float(out.stdout.strip().splitlines()[-1]))
    for tree in trees:
        print(f"{name:16} {tree:28} {1e3 * best[tree]:8.1f} ms (best CPU)")
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")


if __name__ == "__main__":
    main()
