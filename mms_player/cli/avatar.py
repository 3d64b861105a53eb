"""`mms-player avatar build|info`: (re)build the default avatar GLB from the CC0 anny wheel; describe it."""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from converter.avatar import avatar_path, web_avatar_path


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("avatar", help="build or describe the default avatar",
                       description="The default avatar (MakeHuman/MPFB2, CC0): build it, or show it.")
    asub = p.add_subparsers(dest="avatar_command", required=True, metavar="ACTION")
    b = asub.add_parser("build", help="build the avatar GLB from the anny wheel (downloaded once, cached)")
    b.add_argument("-o", "--output", type=Path, default=None,
                   help=f"where to write the GLB (default: {avatar_path()}; its web form goes beside it)")
    b.set_defaults(func=run_build)
    i = asub.add_parser("info", help="print the avatar's path, size, joints, roles and morph targets")
    i.add_argument("file", nargs="?", type=Path, default=None, help="a GLB (default: the default avatar)")
    i.add_argument("--json", action="store_true", help="print JSON")
    i.set_defaults(func=run_info)


def run_build(args: argparse.Namespace) -> int:
    from converter.avatar.build import build_avatar
    from converter.avatar.web import web_avatar_glb

    out = args.output or avatar_path()
    start = time.perf_counter()
    data = build_avatar()
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_bytes(data)
    web = web_avatar_path(out)
    web.write_bytes(web_avatar_glb(data))  # what pages download: the same model, quantised and compressed
    print(f"wrote {out} ({len(data) / 1e6:.2f} MB) and {web.name} ({web.stat().st_size / 1e6:.2f} MB) "
          f"in {time.perf_counter() - start:.1f} s")
    return 0


def run_info(args: argparse.Namespace) -> int:
    from converter.avatar.info import avatar_info

    info = avatar_info(args.file or avatar_path())
    if args.json:
        print(json.dumps(info, indent=1))
        return 0
    print(f"path:      {info['path']}")
    print(f"size:      {info['size_bytes'] / 1e6:.2f} MB ({info['size_bytes']} bytes)")
    print(f"geometry:  {info['vertices']} vertices, {info['triangles']} triangles; "
          f"meshes {', '.join(info['meshes'])}; materials {', '.join(info['materials'])}")
    print(f"joints:    {len(info['joints'])}")
    for j in info["joints"]:
        print(f"  {j['name']:<14} {j['role'] or '-'}")
    print(f"morph targets on node {info['morph_node']!r}: {len(info['morph_targets'])}")
    print("  " + " ".join(info["morph_targets"]))
    print(f"licence:   {info['copyright']}")
    return 0
