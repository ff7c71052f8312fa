"""The README's pymeshlab example runs as written."""
from __future__ import annotations

import re
import subprocess
import sys

import pytest
from conftest import REGISTRY, REPO


def test_pymeshlab_example_runs():
    if not (REGISTRY / "lion-head.off").is_file():
        pytest.skip("registry meshes missing: run 'make meshes'")
    text = (REPO / "README.md").read_text()
    section = text[text.index("## Using it from pymeshlab"):]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    # -P: the installed package, not the source folder (run from the repository for its paths).
    p = subprocess.run([sys.executable, "-P", "-c", code], cwd=REPO, capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr[-3000:]
    values = p.stdout.split()
    assert len(values) == 6 and int(values[1]) > 0 and int(values[3]) > 0, p.stdout
