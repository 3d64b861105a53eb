"""`mms-player serve`: the web player, the API and video export on one local HTTP server."""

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
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from werkzeug.serving import make_server

    from server import close_app, create_app

    config = {k: v for k, v in {"dictionary": args.dictionary, "work_dir": args.work_dir,
                                "video_workers": args.video_workers, "redis_url": args.redis}.items()
              if v is not None}
    app = create_app(config)
    httpd = make_server(args.host, args.port, app, threaded=True)
    print(f"MMS Player on http://{args.host}:{httpd.server_port}/  (Ctrl-C stops)", file=sys.stderr)
    try:
        httpd.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        httpd.server_close()
        close_app(app)
    return 0
