"""The Python code keeps the style of pyproject.toml's [tool.ruff] (lint and format)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import REPO

RUFF = Path(sys.executable).parent / "ruff"
FOLDERS = ["src", "tests", "scripts", "benchmarks", "docs", "sample_meshes"]


@pytest.mark.parametrize("command", [["check"], ["format", "--check"]])
def test_ruff(command):
    ruff = str(RUFF) if RUFF.is_file() else shutil.which("ruff")
    if ruff is None:
        pytest.skip("ruff is not installed (make setup installs it)")
    p = subprocess.run([ruff, *command, "--no-cache", *FOLDERS], cwd=REPO, capture_output=True, text=True)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-1000:]
