"""Shared fixtures: the plugin loaded into real pymeshlab, mesh files written by the tests, and a
runner that applies a filter in a child process so that a crash fails one test, not the run."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import tempfile
import textwrap
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "sample_meshes"))

import pymeshlab  # noqa: E402

import meshlab_featreg  # noqa: E402  (the installed package, not the source folder)
import synthetic  # noqa: E402,F401  (re-exported for the tests)
from meshlab_featreg.io import write_ply  # noqa: E402

REGISTRY = REPO / "sample_meshes" / "registry"
PYMESHLAB_SAMPLES = Path(pymeshlab.__file__).parent / "tests" / "sample_meshes"


def run_module(*args: object, cwd: Path | None = None, timeout: float = 120) -> subprocess.CompletedProcess:
    """``python -m meshlab_featreg ARGS`` in a child process (the command line as users run it)."""
    return subprocess.run(
        [sys.executable, "-m", "meshlab_featreg", *map(str, args)],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def script_help(script: Path) -> str:
    """The ``--help`` text of a Python script of the repository, run from the repository root as
    its users run it; fails the test unless the script exits 0."""
    p = subprocess.run(
        [sys.executable, str(script), "--help"], cwd=REPO, capture_output=True, text=True, timeout=120
    )
    assert p.returncode == 0, p.stderr[-2000:]
    return p.stdout


@pytest.fixture(scope="session", autouse=True)
def loaded_plugin() -> Path:
    return meshlab_featreg.load()


@pytest.fixture
def mesh_file(tmp_path):
    """Write (vertices, faces) as a PLY file in the test's folder and return its path."""
    counter = iter(range(1_000_000))

    def write(vertices, faces, name: str | None = None, **vertex_properties) -> Path:
        path = tmp_path / f"{name or 'mesh'}_{next(counter)}.ply"
        write_ply(path, np.asarray(vertices), None if faces is None else np.asarray(faces), vertex_properties)
        return path

    def write_arrays(vertices, faces, name: str | None = None, quality=None) -> Path:
        path = tmp_path / f"{name or 'arrays'}_{next(counter)}.npz"
        arrays = {"vertices": np.asarray(vertices, dtype=float)}
        if faces is not None:
            arrays["faces"] = np.asarray(faces, dtype=np.int32)
        if quality is not None:
            arrays["quality"] = np.asarray(quality, dtype=float)
        np.savez(path, **arrays)
        return path

    write.arrays = write_arrays

    return write


def load(path: Path | str) -> pymeshlab.MeshSet:
    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(str(path))
    return ms


#: The registry meshes extracted (sample_meshes/fetch_registry_meshes.sh), by name; empty without them.
REGISTRY_MESHES = sorted(p.stem for p in REGISTRY.glob("*.off")) if REGISTRY.is_dir() else []


def registry_arrays(name: str) -> tuple[np.ndarray, np.ndarray]:
    """The vertices and faces of the registry mesh ``name``, as pymeshlab reads them."""
    ms = load(registry_mesh(name))  # kept while the mesh is read: it owns it
    return ms.current_mesh().vertex_matrix(), ms.current_mesh().face_matrix()


def id_attribute(ms: pymeshlab.MeshSet, name: str, mesh_id: int = 0) -> np.ndarray:
    """The per-vertex id attribute ``name`` of mesh ``mesh_id`` (stored as a scalar), as ints."""
    return np.rint(ms.mesh(mesh_id).vertex_custom_scalar_attribute_array(name)).astype(int)


def registry_mesh(name: str) -> Path:
    """A registry mesh (sample_meshes/fetch_registry_meshes.sh); skips when not extracted."""
    p = REGISTRY / f"{name}.off"
    if not p.is_file():
        pytest.skip(f"{p} missing: run 'make meshes'")
    return p


@dataclass
class IsolatedRun:
    returncode: int
    error: str | None  # the exception's message, None when the filter succeeded
    error_type: str | None
    result: dict | None
    stderr: str


def run_isolated(
    mesh: Path | None, filter_name: str, timeout: float = 120, before: list[tuple[str, dict]] = (), **params
) -> IsolatedRun:
    """Apply one filter in a child Python process; a segfault or abort shows as a negative return
    code instead of killing pytest.

    mesh: a mesh file to load; an ``.npz`` with arrays ``vertices`` (and ``faces``, ``quality``)
    that go into ``pymeshlab.Mesh`` unchanged (MeshLab's readers drop NaN vertices, arrays keep
    them); or None for an empty mesh (a loaded mesh whose vertices were all deleted).
    before: filters applied first, as (name, parameters), outside the checked call.
    """
    code = textwrap.dedent(f"""
        import json, sys
        import numpy as np
        import pymeshlab, meshlab_featreg
        meshlab_featreg.load()
        ms = pymeshlab.MeshSet()
        path = {str(mesh) if mesh else None!r}
        if path is None:
            ms.add_mesh(pymeshlab.Mesh(np.eye(3), np.array([[0, 1, 2]])))
            ms.set_selection_all()
            ms.meshing_remove_selected_vertices()
            assert ms.current_mesh().vertex_number() == 0
        elif path.endswith(".npz"):
            a = np.load(path)
            kw = {{"v_scalar_array": a["quality"]}} if "quality" in a else {{}}
            ms.add_mesh(pymeshlab.Mesh(a["vertices"], a["faces"], **kw) if "faces" in a
                        else pymeshlab.Mesh(a["vertices"], **kw))
        else:
            ms.load_new_mesh(path)
        for name, kwargs in {list(before)!r}:
            ms.apply_filter(name, **kwargs)
        try:
            r = ms.apply_filter({filter_name!r}, **json.loads({json.dumps(json.dumps(params))}))
            print(json.dumps({{"result": {{k: (v if isinstance(v, (int, float, str, bool)) else str(v))
                                        for k, v in (r or {{}}).items()}}}}))
        except Exception as e:  # PyMeshLabException, or pymeshlab's own argument checks
            print(json.dumps({{"error": str(e), "type": type(e).__name__}}))
    """)
    # cwd outside the source tree: the child's files (if any) land in a scratch folder.
    p = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=tempfile.gettempdir(),
        env={**os.environ, "PYTHONFAULTHANDLER": "1"},
    )
    out = p.stdout.strip().splitlines()
    data = json.loads(out[-1]) if p.returncode == 0 and out else {}
    return IsolatedRun(
        p.returncode,
        data.get("error"),
        data.get("type"),
        data.get("result"),
        with_sanitizer_headline(p.stderr),
    )


def with_sanitizer_headline(stderr: str) -> str:
    """stderr, and at its end the first line of a sanitizer report if it has one ('make
    test-sanitize'): the tests show the end of stderr, which a long stack trace would fill."""
    m = re.search(r"^.*(runtime error:|ERROR: AddressSanitizer).*$", stderr, re.M)
    return stderr + f"\nfirst sanitizer error: {m.group(0)}\n" if m else stderr
