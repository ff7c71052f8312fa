"""The README's examples run as typed: from the repository root, with the venv's ``python`` (no
``-P``: the source folder must not shadow the installed package), each block after the ones
before it, and its shell commands with the venv's ``bin`` on ``PATH``."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import REGISTRY, REPO

MARK = "### README block "


def _blocks(language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", (REPO / "README.md").read_text(), re.S)


@pytest.fixture(scope="module")
def python_blocks_output() -> list[str]:
    """The stdout of each README python block, the blocks run in order in one interpreter, started
    as ``python -c`` in the repository root (so that the current folder comes first on sys.path,
    as in an interactive session there)."""
    if not (REGISTRY / "lion-head.off").is_file():
        pytest.skip("registry meshes missing: run 'make meshes'")
    blocks = _blocks("python")
    code = "".join(f"print({MARK + str(i)!r})\n{b}" for i, b in enumerate(blocks))
    p = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-3000:]
    outputs = re.split(rf"^{MARK}\d+\n", p.stdout, flags=re.M)[1:]
    assert len(outputs) == len(blocks), p.stdout
    return outputs


def _output_of(outputs: list[str], containing: str) -> str:
    return next(out for b, out in zip(_blocks("python"), outputs) if containing in b)


def test_pymeshlab_example_runs(python_blocks_output):
    values = _output_of(python_blocks_output, "ms.compute_selection_raw_feature_regions(").split()
    assert len(values) == 6 and int(values[1]) > 0 and int(values[3]) > 0, values


def test_api_example_runs(python_blocks_output):
    out = _output_of(python_blocks_output, "meshlab_featreg.extract(")
    assert "convex regions," in out and "ravines" in out, out
    assert (REPO / "out" / "lion-head_features.ply").is_file() and (REPO / "out" / "lion-head.png").is_file()


def test_filter_script_example_runs(python_blocks_output):
    out = _output_of(python_blocks_output, "replay.apply_filter_script()")
    assert int(out.split()[0]) > 1, out  # the replayed chain added layers to fandisk


def test_shipped_script_example_runs(python_blocks_output):
    out = _output_of(python_blocks_output, "shipped_script(")
    assert out.startswith("5 ") and "ravines" in out, out


def test_all_stages_example_runs(python_blocks_output):
    values = [
        int(x)
        for x in _output_of(python_blocks_output, "compute_feature_regions_and_curves(preset=1)").split()
    ]
    assert len(values) == 4 and all(x > 0 for x in values), values


def test_module_entry_runs_from_the_repository_root():
    p = subprocess.run(
        [sys.executable, "-m", "meshlab_featreg", "parameters"],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert p.returncode == 0 and "scale" in p.stdout, p.stderr[-2000:]


def test_command_line_example_runs():
    if not (REGISTRY / "lion-head.off").is_file():
        pytest.skip("registry meshes missing: run 'make meshes'")
    block = next(b for b in _blocks("sh") if "meshlab-featreg extract" in b)
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}"}
    p = subprocess.run(
        ["bash", "-euo", "pipefail", "-c", block],
        cwd=REPO,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert p.returncode == 0, p.stderr[-3000:]
    assert (REPO / "out" / "fandisk_replayed.ply").is_file()
    assert (REPO / "out" / "batch" / "batch_summary.csv").is_file()
