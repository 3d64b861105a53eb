"""`mms-player serve`: the web player, the API and video export on one HTTP server.

By default the production server (gunicorn: worker processes with threads, read deadlines, JSON errors;
server/http_server.py); `--dev` runs werkzeug's development server in this process instead.
"""

from __future__ import annotations

import argparse
import sys

from .options import add_dictionary_option


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("serve", help="run the web player and the API (http://127.0.0.1:8000/)",
                       description="Serve the editor, the widget, the API and video export.")
    p.add_argument("--host", default="127.0.0.1", help="interface to listen on (default 127.0.0.1)")
    p.add_argument("--port", type=int, default=8000, help="port (default 8000; 0 = any free port)")
    add_dictionary_option(p)
    p.add_argument("--work-dir", metavar="DIR", default=None, help="where video exports are written")
    p.add_argument("--video-workers", type=int, default=None,
                   help="browsers rendering video chunks at once here (default 1; not with --redis)")
    p.add_argument("--redis", metavar="URL", default=None,
                   help="put video jobs on RQ at this Redis (redis://HOST:PORT/0; env "
                        "MMS_PLAYER_REDIS_URL); `mms-player worker` renders them")
    p.add_argument("--workers", type=int, default=None,
                   help="server processes (default 2; env MMS_PLAYER_HTTP_WORKERS)")
    p.add_argument("--dev", action="store_true",
                   help="werkzeug's development server in one process (no read deadlines: local use only)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from server import close_app, create_app
    from server.config import ServerConfig

    config = {k: v for k, v in {"dictionary": args.dictionary, "work_dir": args.work_dir,
                                "video_workers": args.video_workers, "redis_url": args.redis,
                                "http_workers": args.workers}.items()
              if v is not None}
    settings = ServerConfig.from_sources(config)  # bad settings fail here, before any process starts
    if args.dev:
        return _dev(args, create_app(config), close_app)
    from server.http_server import listen, serve

    sock = listen(args.host, args.port)
    host = f"[{args.host}]" if ":" in args.host else args.host
    print(f"MMS Player on http://{host}:{sock.getsockname()[1]}/  (Ctrl-C stops)", file=sys.stderr,
          flush=True)
    serve(lambda: create_app(config), sock, workers=settings.http_workers, threads=settings.http_threads,
          read_timeout=settings.read_timeout, keepalive=settings.keepalive)
    return 0


def _dev(args: argparse.Namespace, app, close_app) -> int:
    from werkzeug.serving import make_server

    httpd = make_server(args.host, args.port, app, threaded=True)
    print(f"MMS Player on http://{args.host}:{httpd.server_port}/  (development server; Ctrl-C stops)",
          file=sys.stderr, flush=True)
    try:
        httpd.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        httpd.server_close()
        close_app(app)
    return 0
