"""scripts/setup.sh is idempotent: with nothing changed, a second run does no step."""

import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_second_setup_run_skips_every_step():
    result = subprocess.run(["bash", str(ROOT / "scripts" / "setup.sh")], capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr
    again = subprocess.run(["bash", str(ROOT / "scripts" / "setup.sh")], capture_output=True, text=True, timeout=120)
    assert again.returncode == 0 and again.stderr == "" and again.stdout == ""
