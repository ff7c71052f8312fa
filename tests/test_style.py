"""The code keeps its style: Python that of pyproject.toml's [tool.ruff] (lint and format), C++ that of
.clang-format."""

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


def test_clang_format():
    clang_format = shutil.which("clang-format")
    if clang_format is None:
        pytest.skip("clang-format is not installed (make setup installs it as root)")
    files = sorted(
        str(p.relative_to(REPO))
        for d in ("core", "plugin", "tests")
        for p in (REPO / "filters" / d).iterdir()
        if p.suffix in (".h", ".cpp")
    )
    p = subprocess.run(
        [clang_format, "--dry-run", "--Werror", *files], cwd=REPO, capture_output=True, text=True
    )
    assert p.returncode == 0, p.stderr[-3000:]
