"""The pure cores type-check (mypy.ini lists them)."""
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_cores_pass_mypy():
    pytest.importorskip('mypy')
    proc = subprocess.run([sys.executable, '-m', 'mypy', '--no-error-summary'], cwd=ROOT,
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
