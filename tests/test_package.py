"""The Python package: loading is idempotent, filters are bound as MeshSet methods, a missing
plugin gives build instructions, importing never disturbs plain pymeshlab, and the float build
(for MeshLab desktop) really is the float variant."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import textwrap
from pathlib import Path

import pymeshlab
import pytest

import meshlab_featreg


def _python(code: str, **env: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        cwd=tempfile.gettempdir(),
        env={**os.environ, **env},
        timeout=120,
    )


def test_load_is_idempotent_and_binds_methods():
    first = meshlab_featreg.load()
    second = meshlab_featreg.load()
    assert first == second == meshlab_featreg.plugin_path()
    assert first.name == "libfilter_featreg.so" and first.is_file()
    for name in meshlab_featreg.FILTERS:
        assert name in pymeshlab.filter_list()
        assert callable(getattr(pymeshlab.MeshSet, name))


def test_import_alone_leaves_pymeshlab_untouched():
    p = _python("""
        import pymeshlab, meshlab_featreg
        assert "compute_scalar_feature_weights_by_hinge_angle" not in pymeshlab.filter_list()
        ms = pymeshlab.MeshSet()
        ms.create_sphere()
        ms.compute_scalar_by_discrete_curvature_per_vertex()
        print("ok")
    """)
    assert p.returncode == 0 and p.stdout.strip() == "ok", p.stderr


def test_missing_plugin_says_how_to_build(tmp_path):
    # A copy of the package without its lib/ folder: what a source checkout without a build has.
    pkg = Path(meshlab_featreg.__file__).parent
    shutil.copytree(pkg, tmp_path / "meshlab_featreg", ignore=shutil.ignore_patterns("lib", "__pycache__"))
    p = _python(
        """
        import meshlab_featreg
        try:
            meshlab_featreg.load()
        except meshlab_featreg.PluginNotFoundError as e:
            print(e)
    """,
        PYTHONPATH=str(tmp_path),
    )
    assert p.returncode == 0, p.stderr
    assert "pip install ." in p.stdout and "libfilter_featreg.so" in p.stdout


def test_plugin_env_variable_must_name_a_file():
    p = _python(
        """
        import meshlab_featreg
        try:
            meshlab_featreg.load()
        except meshlab_featreg.PluginNotFoundError as e:
            print(e)
    """,
        MESHLAB_FEATREG_PLUGIN="/nonexistent/libfilter_featreg.so",
    )
    assert p.returncode == 0 and "MESHLAB_FEATREG_PLUGIN" in p.stdout, p.stderr


def test_float_build_is_refused_by_double_pymeshlab():
    """The float variant (MeshLab desktop) must not be the double one: pymeshlab refuses it."""
    float_plugin = os.environ.get("FEATREG_FLOAT_PLUGIN")
    if not float_plugin or not Path(float_plugin).is_file():
        pytest.skip("FEATREG_FLOAT_PLUGIN not set: run through 'make test'")
    # The float build is not linked to libmeshlab-common (MeshLab desktop provides it); make the
    # copy in pymeshlab global, as the desktop program is, so that its symbols resolve.
    p = _python(f"""
        import ctypes, pathlib, pymeshlab
        lib = pathlib.Path(pymeshlab.__file__).parent / "lib" / "libmeshlab-common.so"
        ctypes.CDLL(str(lib), mode=ctypes.RTLD_GLOBAL)
        try:
            pymeshlab.load_plugin({float_plugin!r})
            print("loaded")
        except pymeshlab.PyMeshLabException as e:
            print("refused:", e)
    """)
    assert p.returncode == 0, p.stderr
    assert p.stdout.startswith("refused") and "precision" in p.stdout.lower(), p.stdout
