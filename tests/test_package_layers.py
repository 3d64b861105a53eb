"""The packages depend one way: converter.mms (the format) never imports the planner, realisation or
the pipeline, so importing the format alone loads none of them (no cycle to hide)."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
LOWER = ("converter.timeline", "converter.realize", "converter.pipeline", "converter.writers")


def _imports(path: Path, package: str) -> set[str]:
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            base = package.split(".")[: len(package.split(".")) - node.level + 1] if node.level else []
            out.add(".".join(base + ([node.module] if node.module else [])))
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
    return out


def test_the_format_package_imports_no_later_stage() -> None:
    for path in sorted((ROOT / "converter" / "mms").glob("*.py")):
        bad = {m for m in _imports(path, "converter.mms") if m.startswith(LOWER)}
        assert not bad, f"{path.relative_to(ROOT)} imports {sorted(bad)}"


def test_importing_the_format_loads_no_later_stage() -> None:
    code = ("import sys, converter.mms, converter.mms.schema; "
            f"print(sorted(m for m in sys.modules if m.startswith({LOWER!r})))")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, check=True, capture_output=True, text=True)
    assert out.stdout.strip() == "[]"
