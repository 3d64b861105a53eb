"""Realisation latency over HTTP under load: POST /api/realize (glb) from 8 concurrent clients against
the real server (werkzeug, threaded) on a free port. Prints p50 / p99 / mean and throughput.

Run: .venv/bin/python bench/bench_server.py [--clients 8] [--requests 80] [--format glb]
"""

from __future__ import annotations

import argparse
import logging
import statistics
import sys
import tempfile
import threading
import time
import urllib.request
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from server import close_app, create_app  # noqa: E402

EXAMPLES = ROOT.parent / "shared" / "mms-examples"
FALLBACK = "maingloss,duration,transition\n" + "INDEX,0.6,0.2\nNICHT,0.6,0.2\n" * 4


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(round(q / 100 * (len(ordered) - 1))))]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--clients", type=int, default=8)
    ap.add_argument("--requests", type=int, default=80)
    ap.add_argument("--format", default="glb")
    ap.add_argument("--example", default="TorsoRot-HandReloc-INDEX-X6.mms.csv")
    args = ap.parse_args()
    path = EXAMPLES / args.example
    data = path.read_bytes() if path.is_file() else FALLBACK.encode()

    from werkzeug.serving import make_server

    logging.getLogger("werkzeug").setLevel(logging.WARNING)  # no line per request

    app = create_app({"work_dir": tempfile.mkdtemp(prefix="mms-bench-server-"), "compute_queue": 64})
    httpd = make_server("127.0.0.1", 0, app, threaded=True)
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    url = f"http://127.0.0.1:{httpd.server_port}/api/realize?format={args.format}"

    def one(_: int) -> float:
        t0 = time.perf_counter()
        req = urllib.request.Request(url, data=data, method="POST", headers={"Content-Type": "text/csv"})
        with urllib.request.urlopen(req, timeout=120) as resp:
            resp.read()
            assert resp.status == 200
        return time.perf_counter() - t0

    try:
        one(0)  # warm-up: clip cache, imports
        solo = [one(k) for k in range(10)]
        t0 = time.perf_counter()
        with ThreadPoolExecutor(args.clients) as pool:
            times = list(pool.map(one, range(args.requests)))
        wall = time.perf_counter() - t0
    finally:
        httpd.shutdown()
        close_app(app)
    ms = [t * 1000 for t in times]
    print(f"POST /api/realize?format={args.format}, {path.name if path.is_file() else 'fallback MMS'}, "
          f"{len(data)} bytes")
    print(f"  1 client  : p50 {statistics.median(solo) * 1000:7.1f} ms")
    print(f"  {args.clients} clients : p50 {percentile(ms, 50):7.1f} ms   p99 {percentile(ms, 99):7.1f} ms"
          f"   mean {statistics.fmean(ms):7.1f} ms   {args.requests / wall:5.1f} requests/s"
          f" ({args.requests} requests)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
