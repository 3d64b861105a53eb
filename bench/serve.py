"""The real server app of a browser benchmark, on a free local port in a thread of the benchmark."""

from __future__ import annotations

import threading

from werkzeug.serving import BaseWSGIServer, make_server


def serve(app) -> tuple[BaseWSGIServer, str]:
    """(the running server, its base URL); `server.shutdown()` stops it."""
    httpd = make_server("127.0.0.1", 0, app, threaded=True)
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    return httpd, f"http://127.0.0.1:{httpd.server_port}"
