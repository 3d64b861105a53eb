"""`mms-player realize FILE -o OUT`: an MMS as avatar animation (.glb/.gltf), BVH, upstream JSON, or
FBX / .blend (through Blender: the [blender] extra)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TextIO

from converter.limits import MAX_FPS

from .options import add_mirror_option, add_plan_options, plan_options

EXIT_OK = 0
EXIT_INVALID = 2
FORMATS = {".glb": "glb", ".gltf": "gltf", ".bvh": "bvh", ".json": "json", ".fbx": "fbx", ".blend": "blend"}


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("realize", help="realise an MMS as animation (GLB, glTF, BVH, JSON, FBX, .blend)",
                       description="Read, plan and realise an MMS; write the animation. Exit 2 on bad input.")
    p.add_argument("file", metavar="FILE", help="the MMS (.mms.csv)")
    p.add_argument("-o", "--output", required=True, metavar="OUT",
                   help="output file: .glb / .gltf (avatar animation), .bvh, .json (upstream animation "
                        "JSON), .fbx / .blend (an armature with the action; needs the [blender] extra)")
    add_plan_options(p)
    add_mirror_option(p)
    p.add_argument("--fps", type=float, default=60.0, metavar="N",
                   help=f"output frame rate (default 60, at most {MAX_FPS:g})")
    p.add_argument("--embed-avatar", action="store_true",
                   help="include the avatar in the .glb/.gltf: one file any glTF viewer plays")
    p.set_defaults(func=run, mode="auto")


def _fail(message: str, err: TextIO) -> int:
    print(f"mms-player realize: error: {message}", file=err)
    return EXIT_INVALID


def run(args: argparse.Namespace, out: TextIO | None = None, err: TextIO | None = None) -> int:
    out, err = out or sys.stdout, err or sys.stderr
    from converter import pipeline
    from converter.dictionary import load_dictionary
    from converter.mms import Diagnostic

    target = Path(args.output)
    fmt = FORMATS.get(target.suffix.lower())
    if fmt is None:
        return _fail(f"{target}: unknown output type {target.suffix or '(none)'!r}; use "
                     + ", ".join(FORMATS), err)
    if not (args.fps > 0 and args.fps <= MAX_FPS):
        return _fail(f"--fps {args.fps:g}: give a frame rate between 1 and {MAX_FPS:g}", err)
    if not Path(args.file).is_file():
        return _fail(f"{args.file}: no such file", err)
    try:
        dictionary = load_dictionary(args.dictionary)
    except ValueError as exc:
        return _fail(str(exc), err)
    result = pipeline.check(args.file, dictionary, plan_options(args))
    for d in result.warnings + result.errors:
        print(str(d), file=err)
    if not result.ok or result.plan is None:
        print(f"INVALID: {len(result.errors)} error(s)", file=err)
        return EXIT_INVALID
    try:
        realised = pipeline.realise(result.plan, dictionary,
                                    pipeline.RealizeOptions(fps=args.fps, mirror=args.mirror))
    except ValueError as exc:
        return _fail(str(exc), err)
    for w in realised.warnings:
        print(f"warning: {Diagnostic(**w).where()}: {w['message']}", file=err)
    if fmt in ("fbx", "blend"):  # Blender writes the file itself
        from converter.writers.blender_files import write_blender_file

        try:
            write_blender_file(realised.motion, target, pipeline.dictionary_rig(dictionary))
        except ValueError as exc:
            return _fail(str(exc), err)
        m = realised.motion
        print(f"{target}: {m.frames} frames, {m.duration:.2f} s at {m.fps:g} fps, "
              f"{target.stat().st_size} bytes", file=out)
        return EXIT_OK
    embed = None
    if fmt in ("glb", "gltf") and args.embed_avatar:
        from converter.avatar import avatar_path

        embed = avatar_path()
    data = pipeline.write(realised, fmt, dictionary, embed_avatar=embed)
    try:
        target.write_bytes(data)
    except OSError as exc:
        return _fail(f"{target}: cannot write ({exc.strerror})", err)
    m = realised.motion
    print(f"{target}: {m.frames} frames, {m.duration:.2f} s at {m.fps:g} fps, {len(data)} bytes", file=out)
    return EXIT_OK
