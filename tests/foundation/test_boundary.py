"""The sim is one implementation of the robot: nothing but the sim's own package imports cassl_sim."""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ("src/cassl", "cassl_planner", "cassl_learner")  # every node but the sim's, and the cores they use


def _imported_modules(path: Path) -> set[str]:
    modules = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            modules.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            modules.add(node.module)
    return modules


def test_no_package_outside_the_sim_imports_it():
    files = [f for package in PACKAGES for f in sorted((ROOT / package).rglob("*.py"))]
    assert len(files) > 50  # the scan sees the packages
    offenders = {str(f.relative_to(ROOT)): sorted(m for m in _imported_modules(f) if m.split(".")[0] == "cassl_sim")
                 for f in files}
    assert {f: m for f, m in offenders.items() if m} == {}


def test_the_scan_finds_an_import_of_the_sim(tmp_path):
    module = tmp_path / "m.py"
    module.write_text("def f():\n    from cassl_sim.world import SimWorld\n    import cassl_sim.objects as o\n")
    assert _imported_modules(module) == {"cassl_sim.world", "cassl_sim.objects"}
