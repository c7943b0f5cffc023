"""House rules that keep the layers apart (STYLE.md, rule 1)."""

import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _imported_modules(path: Path):
    tree = ast.parse(path.read_text(), filename=str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            yield node.module


def test_contact_package_never_imports_exudyn_or_vtmodel():
    offenders = []
    for path in sorted((ROOT / "contact").rglob("*.py")):
        for module in _imported_modules(path):
            top = module.split(".")[0]
            if top in ("exudyn", "vtmodel"):
                offenders.append(f"{path.relative_to(ROOT)} imports {module}")
    assert offenders == []


def test_importing_contact_does_not_load_exudyn():
    code = "import sys, contact, contact.rheology, contact.asperity, contact.friction; print('exudyn' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    assert out.stdout.strip() == "False"


def test_no_module_exceeds_800_lines():
    long = [f"{p.relative_to(ROOT)}: {n}" for p in ROOT.glob("*/**/*.py")
            if ".venv" not in p.parts and (n := len(p.read_text().splitlines())) > 800]
    assert long == []
