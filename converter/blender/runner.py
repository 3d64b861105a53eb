"""Run converter/blender/worker.py in a Python that has Blender's module `bpy`.

Why a separate process: `bpy` is a process-wide singleton (one scene, one file open, its own handlers
and memory), which the engine must not carry, and the PyPI wheel (bpy 4.2) exists for CPython 3.11
only: a project on another Python can point MMS_BPY_PYTHON at one that has it. The optional extra
`mms-player[blender]` installs bpy into the project's own environment.
"""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

WORKER = Path(__file__).with_name("worker.py")
ENV_PYTHON = "MMS_BPY_PYTHON"
INSTALL_HINT = ("install the optional extra: pip install 'mms-player[blender]' (Blender's bpy 4.2, "
                f"CPython 3.11), or set {ENV_PYTHON} to a Python that has bpy")


class BlenderMissingError(ValueError):
    """No Python with bpy here; the message says how to get one (a ValueError: what was asked cannot be
    done with this installation, reported like bad input, without a stack trace)."""


class BlenderError(ValueError):
    """Blender could not do the job (the message names the file)."""


def blender_python() -> str:
    """The Python that runs the worker: MMS_BPY_PYTHON, else this one when it has bpy."""
    exe = os.environ.get(ENV_PYTHON)
    if exe:
        if not Path(exe).is_file():
            raise BlenderMissingError(f"{ENV_PYTHON}={exe}: no such Python; {INSTALL_HINT}")
        return exe
    if importlib.util.find_spec("bpy") is None:
        raise BlenderMissingError(f"Blender's Python module bpy is not installed: {INSTALL_HINT}")
    return sys.executable


def blender_available() -> bool:
    try:
        blender_python()
    except BlenderMissingError:
        return False
    return True


def run_worker(job: dict, work_dir: Path, what: str, timeout: float = 1800.0) -> list[dict]:
    """Run one job (see the worker's docstring); the results, one per file. `what` names the job in
    errors (e.g. the folder being imported)."""
    exe = blender_python()
    job_file = work_dir / "job.json"
    job_file.write_text(json.dumps(job), encoding="utf-8")
    try:
        res = subprocess.run([exe, str(WORKER), str(job_file)], capture_output=True, text=True,
                             timeout=timeout, cwd=work_dir)
    except subprocess.TimeoutExpired:
        raise BlenderError(f"{what}: Blender did not finish within {timeout:.0f} s") from None
    line = next((x for x in reversed(res.stdout.splitlines()) if x.startswith("RESULT ")), None)
    if line is None:
        tail = (res.stderr or res.stdout).strip().splitlines()[-3:]
        said = " / ".join(tail) or "no output"
        raise BlenderError(f"{what}: Blender stopped (exit {res.returncode}): {said}")
    body = json.loads(line[len("RESULT "):])
    if "fatal" in body:
        raise BlenderMissingError(f"{exe}: {body['fatal']}; {INSTALL_HINT}")
    return body["results"]
