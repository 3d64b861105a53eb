"""Test helper: the Khronos glTF Validator's report for a file, via `node scripts/validate-gltf.mjs`."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SCRIPT = ROOT / "scripts" / "validate-gltf.mjs"


def validate(path: str | Path) -> dict:
    """The validator's JSON report (issues.numErrors/numWarnings/numInfos/numHints, issues.messages, info).

    Skips the calling test when node or the npm package is missing; fails it when the file cannot even
    be parsed as glTF/GLB (the script exits 2 then).
    """
    node = shutil.which("node")
    if node is None or not (ROOT / "node_modules" / "gltf-validator").is_dir():
        pytest.skip("node or node_modules/gltf-validator is missing (run `make setup`)")
    proc = subprocess.run(
        [node, str(SCRIPT), str(path)], cwd=ROOT, capture_output=True, text=True, timeout=300
    )
    if proc.returncode not in (0, 1):
        raise AssertionError(f"gltf-validator could not read {path}: {proc.stderr.strip()}")
    return json.loads(proc.stdout)


def problems(report: dict, max_severity: int = 1) -> list[dict]:
    """Messages at or above a severity (0 = error, 1 = warning, 2 = info, 3 = hint)."""
    return [m for m in report["issues"]["messages"] if m["severity"] <= max_severity]
