"""`mms-player worker --redis URL`: render video chunks from the RQ queue, with its own headless Chromium."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("worker", help="render queued video chunks (RQ on Redis; needs the [queue] extra)",
                       description="An RQ worker for MP4 export: takes chunks of video jobs from "
                                   "Redis, renders them in its own headless Chromium, and joins an export's "
                                   "chunks when its last one is done. Run one per core, on any machine that "
                                   "reaches Redis and the shared work folder.")
    p.add_argument("--redis", metavar="URL", default=os.environ.get("MMS_PLAYER_REDIS_URL"),
                   help="the Redis the server queues on, e.g. redis://host:6379/0 (env MMS_PLAYER_REDIS_URL)")
    p.add_argument("--work-dir", metavar="DIR", default=None,
                   help="this machine's path of the shared work folder (default: the path the server gave)")
    p.add_argument("--burst", action="store_true", help="stop when the queue is empty")
    p.add_argument("--name", default=None, help="worker name (default: RQ's, host and pid)")
    p.add_argument("--abandon-after", type=int, default=None, metavar="S",
                   help="seconds without a heartbeat before another worker re-queues this one's chunk "
                        "(default 30)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if not args.redis:
        print("mms-player worker: error: give --redis URL (or set MMS_PLAYER_REDIS_URL)", file=sys.stderr)
        return 2
    try:
        from server.video.rq_worker import ABANDON_AFTER, MAINTENANCE_INTERVAL, run_worker
    except ImportError as exc:
        print(f"mms-player worker: error: {exc} (pip install 'mms-player[queue]')", file=sys.stderr)
        return 2
    abandon = args.abandon_after or ABANDON_AFTER
    print(f"mms-player worker on {args.redis} (pid {os.getpid()})", file=sys.stderr, flush=True)
    run_worker(args.redis, Path(args.work_dir) if args.work_dir else None, burst=args.burst, name=args.name,
               abandon_after=abandon, maintenance_interval=min(MAINTENANCE_INTERVAL, max(1, abandon // 2)))
    return 0
