"""The package's type hints hold: mypy, configured in pyproject.toml, finds no error in src/camlie."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("mypy")

ROOT = Path(__file__).resolve().parent.parent


def test_mypy_reports_no_errors():
    """``python -m mypy`` with the project's [tool.mypy] settings (files = src/camlie) exits 0; its
    cache (.mypy_cache, ignored by git) makes the second run a few seconds."""
    proc = subprocess.run([sys.executable, "-m", "mypy"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "Success: no issues found" in proc.stdout
