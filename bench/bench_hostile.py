"""Hostile requests at scale against a real `mms-player serve` (gunicorn, default settings but a 5 s
read deadline): every request of tests/hostile.py, `--rounds` times, from `--clients` concurrent
clients, with valid realisations mixed in. Prints the answers by status, 5xx and non-JSON errors,
latency of the valid requests, and the server's memory (PSS of its process tree) before, at the
peak and after.

Run: .venv/bin/python bench/bench_hostile.py [--rounds 10] [--clients 8]
"""

from __future__ import annotations

import argparse
import collections
import statistics
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

from hostile import MMS, hostile_requests, start_server, stop_server  # noqa: E402

WARM = ["/api/check", "/api/realize?format=glb", "/api/realize?format=gltf", "/api/realize?format=bvh",
        "/api/realize?format=json", "/api/realize?format=paths", "/api/mms/animation"]


def warm_up(server) -> None:
    """Every kind of work, several at once, so each compute worker has loaded what it loads on first
    use: the memory baseline is a served server, not a cold one."""
    for _ in range(2):
        with ThreadPoolExecutor(8) as pool:
            list(pool.map(lambda path: server.request("POST", path, MMS, {"Content-Type": "text/csv"}),
                          WARM * 2))
    time.sleep(1.5)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=10)
    ap.add_argument("--clients", type=int, default=8)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        server = start_server(Path(tmp) / "work", Path(tmp) / "server.log",
                              {"MMS_PLAYER_READ_TIMEOUT": "5", "MMS_PLAYER_JOB_RATE": "0"})
        try:
            valid = ("valid realize", f"POST /api/realize?format=glb HTTP/1.1\r\nHost: x\r\nContent-Type: "
                     f"text/csv\r\nContent-Length: {len(MMS)}\r\n\r\n".encode() + MMS)
            cases = hostile_requests(server.port, 1_000_000) + [valid] * 10
            warm_up(server)
            start = server.pss()
            peak = [start]
            stop = threading.Event()

            def sample() -> None:
                while not stop.is_set():
                    peak[0] = max(peak[0], server.pss())
                    time.sleep(0.5)

            sampler = threading.Thread(target=sample, daemon=True)
            sampler.start()
            work = [c for _ in range(args.rounds) for c in cases]
            t0 = time.monotonic()
            with ThreadPoolExecutor(args.clients) as pool:
                results = list(pool.map(lambda c: (c[0], server.exchange(c[1], timeout=60)), work))
            wall = time.monotonic() - t0
            stop.set()
            sampler.join()
            time.sleep(2.0)
            end = server.pss()
        finally:
            stop_server(server)
    statuses = collections.Counter(r.status for _, r in results)
    five = [(n, r.status) for n, r in results if r.status >= 500]
    not_json = [n for n, r in results if r.status >= 400 and not r.is_json_error]
    ok = [r.seconds for n, r in results if n == "valid realize"]
    slowest = max(((r.seconds, n) for n, r in results if n != "valid realize"), default=(0.0, ""))
    print(f"requests: {len(results)} ({len(cases)} kinds x {args.rounds} rounds, {args.clients} clients, "
          f"{wall:.1f} s)")
    print("statuses: " + ", ".join(f"{k}: {v}" for k, v in sorted(statuses.items())))
    print(f"5xx: {len(five)} {collections.Counter(five).most_common(5)}")
    print(f"errors that are not JSON: {len(not_json)} {collections.Counter(not_json).most_common(5)}")
    print(f"valid realisations meanwhile: {len(ok)}, all 200: "
          f"{all(r.status == 200 for n, r in results if n == 'valid realize')}, "
          f"p50 {statistics.median(ok) * 1000:.0f} ms, max {max(ok) * 1000:.0f} ms")
    print(f"slowest hostile answer: {slowest[0]:.1f} s ({slowest[1]})")
    print(f"server PSS: start {start / 2**20:.0f} MB, peak {peak[0] / 2**20:.0f} MB, "
          f"after {end / 2**20:.0f} MB ({(end / start - 1) * 100:+.1f} %)")
    return 0 if not five and not not_json and end <= 1.10 * start else 1


if __name__ == "__main__":
    raise SystemExit(main())
