"""EXT_meshopt_compression (converter/gltf/passes/meshopt.py) on the avatar and on an animation: bytes
as written and after gzip -9 (what an HTTP server sending gzip delivers), encode and decode time.

    .venv/bin/python bench/bench_gltf_meshopt.py

Needs the anny wheel (cached by `mms-player avatar build`) for the avatar rows.
"""

from __future__ import annotations

import gzip
import sys
import time
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from converter.avatar import load_avatar_skeleton  # noqa: E402
from converter.avatar.glb import avatar_document  # noqa: E402
from converter.avatar.model import build_model  # noqa: E402
from converter.avatar.source import anny_wheel  # noqa: E402
from converter.dictionary import load_dictionary  # noqa: E402
from converter.gltf import Document, glb, read_accessor, read_glb  # noqa: E402
from converter.gltf.passes import meshopt_compress  # noqa: E402
from converter.pipeline import check  # noqa: E402
from converter.realize import realize  # noqa: E402
from converter.writers.glb import build_document  # noqa: E402


def best(f, runs: int = 5) -> tuple[float, object]:
    times, out = [], None
    for _ in range(runs):
        t = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t)
    return min(times), out


def write(make, compressed: bool) -> bytes:
    doc: Document = make()
    if compressed:
        meshopt_compress(doc)
    return glb(doc)


def read_all(doc: Document) -> list:
    return [read_accessor(doc, i) for i in range(len(doc.json["accessors"]))]


def row(name: str, make) -> None:
    for compressed in (False, True):
        t_write, data = best(lambda c=compressed: write(make, c))
        doc = read_glb(data)
        t_read, _ = best(lambda d=doc: read_all(d))
        label = f"{name} {'meshopt' if compressed else 'plain'}"
        print(f"{label:28} {len(data):10d} {len(gzip.compress(data, 9)):10d} {t_write * 1000:9.0f} "
              f"{t_read * 1000:9.0f}")


def main() -> None:
    print(f"{'file':28} {'bytes':>10} {'gzip -9':>10} {'write ms':>9} {'read ms':>9}")
    with zipfile.ZipFile(anny_wheel()) as z:
        model = build_model(z, load_avatar_skeleton())
    row("avatar", lambda: avatar_document(model))
    d = load_dictionary()
    rows = "".join(f"{g},1.0,0.2\n" for g in ["INDEX", "NICHT"] * 10)
    text = ("maingloss,duration,transition\n" + rows).encode()
    motion = realize(check(text, d).plan, d).motion
    row(f"animation {motion.duration:.0f} s", lambda: build_document(motion, load_avatar_skeleton()))


if __name__ == "__main__":
    main()
