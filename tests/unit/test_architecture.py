"""House rules: the layers apart, module size, the physics reference in the repository (STYLE.md)."""

import ast
import re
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


PACKAGES = ("contact", "vtmodel")


def _package_modules():
    return [p for package in PACKAGES for p in sorted((ROOT / package).rglob("*.py"))]


def test_no_package_module_exceeds_650_lines():
    """STYLE.md rule 2: modules of a few hundred lines, split before 650."""
    long = [f"{p.relative_to(ROOT)}: {n}" for p in _package_modules() if (n := len(p.read_text().splitlines())) > 650]
    assert long == []


def test_the_physics_reference_cited_is_in_the_repository():
    """Docstrings cite docs/physics.md by section; every cited section exists there."""
    physics = (ROOT / "docs" / "physics.md").read_text()
    sections = {int(m) for m in re.findall(r"^## (\d+)\.", physics, flags=re.M)}
    assert sections == set(range(1, 10))
    cited, stale = set(), []
    for path in _package_modules() + sorted((ROOT / "tests").rglob("*.py")):
        text = path.read_text()
        if re.search(r"\bSPEC\b", text):
            stale.append(str(path.relative_to(ROOT)))
        cited |= {int(n) for n in re.findall(r"physics\.md sections? (\d)", text)}
    assert stale == [] and cited <= sections
