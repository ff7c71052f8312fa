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


def _python_block(containing: str) -> str:
    """The README's first python code block that contains ``containing``."""
    blocks = re.findall(r"```python\n(.*?)```", (REPO / "README.md").read_text(), re.S)
    return next(b for b in blocks if containing in b)


def test_shipped_script_example_runs():
    if not (REGISTRY / "lion-head.off").is_file():
        pytest.skip("registry meshes missing: run 'make meshes'")
    code = _python_block("shipped_script(")
    p = subprocess.run([sys.executable, "-P", "-c", code], cwd=REPO, capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr[-3000:]
    assert p.stdout.startswith("5 ") and "ravines" in p.stdout, p.stdout


def test_all_stages_example_runs():
    if not (REGISTRY / "lion-head.off").is_file():
        pytest.skip("registry meshes missing: run 'make meshes'")
    snippet = _python_block("compute_feature_regions_and_curves(preset=1)")
    code = ("import pymeshlab, meshlab_featreg\nmeshlab_featreg.load()\nms = pymeshlab.MeshSet()\n"
            "ms.load_new_mesh('sample_meshes/registry/lion-head.off')\n" + snippet)
    p = subprocess.run([sys.executable, "-P", "-c", code], cwd=REPO, capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr[-3000:]
    values = [int(x) for x in p.stdout.split()]
    assert len(values) == 4 and all(x > 0 for x in values), p.stdout
