"""The layers: nothing but the sim's own package imports cassl_sim (the sim is one implementation of the robot);
the cores (cassl_base, the ground floor, and the learner, planner and sim) import neither cassl nor rclpy outside
their node files (for the sim also its in-process robot and Gymnasium environment, which wire it to cassl's
perception, policy and trial as its node wires it to ROS), and the ground floor imports no other core."""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ("src/cassl", "cassl_base", "cassl_planner", "cassl_learner")  # every node but the sim's, and the cores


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


CORES = ("cassl_base", "cassl_learner", "cassl_planner", "cassl_sim")  # ROS-free but for their node files
NODE_FILES = ("cassl_planner/node.py", "cassl_sim/node.py", "cassl_sim/handlers/",
              "cassl_sim/robot.py", "cassl_sim/gym_env.py")  # the sim wired to the app: to ROS, or in-process


def test_the_cores_import_neither_cassl_nor_rclpy_outside_their_node_files():
    files = [f for core in CORES for f in sorted((ROOT / core).rglob("*.py"))
             if not str(f.relative_to(ROOT)).startswith(NODE_FILES)]
    assert len(files) > 30
    offenders = {str(f.relative_to(ROOT)): sorted(m for m in _imported_modules(f)
                                                  if m.split(".")[0] in ("cassl", "rclpy")) for f in files}
    assert {f: m for f, m in offenders.items() if m} == {}


def test_the_ground_floor_imports_no_other_core():
    files = sorted((ROOT / "cassl_base").rglob("*.py"))
    offenders = {str(f.relative_to(ROOT)): sorted(m for m in _imported_modules(f) if m.split(".")[0] in CORES[1:])
                 for f in files}
    assert {f: m for f, m in offenders.items() if m} == {}
