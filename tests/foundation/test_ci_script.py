"""`.ci/run` fails when pytest fails, exit 5 (no test collected) included, and passes only on a green suite."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _tree(tmp_path: Path, test_rc: int) -> Path:
    """A copy of .ci/run beside stand-ins for setup, ruff and the test command, the last exiting test_rc."""
    (tmp_path / ".ci").mkdir()
    shutil.copy(ROOT / ".ci" / "run", tmp_path / ".ci" / "run")
    for path, body in (("scripts/setup.sh", "exit 0"), (".venv/bin/ruff", "exit 0"),
                       ("scripts/test", f"exit {test_rc}")):
        stand_in = tmp_path / path
        stand_in.parent.mkdir(parents=True, exist_ok=True)
        stand_in.write_text(f"#!/usr/bin/env bash\n{body}\n")
        stand_in.chmod(0o755)
    return tmp_path


@pytest.mark.parametrize("test_rc, ci_rc", [(0, 0), (1, 1), (5, 5)])
def test_ci_exits_with_the_suites_code_no_tests_collected_included(tmp_path, test_rc, ci_rc):
    tree = _tree(tmp_path, test_rc)
    done = subprocess.run(["bash", str(tree / ".ci" / "run")], capture_output=True, text=True, timeout=30)
    assert done.returncode == ci_rc
    assert ("collected no tests" in done.stdout) == (test_rc == 5)
