"""A failed filter of the plugin leaves the process sound (filters/plugin/pymeshlab_log.h).

The loop of the field report: make a MeshSet, catch the failure of one of the plugin's filters,
free the MeshSet, then load a file into a new MeshSet and run a stage on it. Before the fix,
pymeshlab's log still pointed into the freed MeshSet and most processes died (SIGSEGV, "malloc():
smallbin double linked list corrupted", std::bad_alloc) within ten passes. Every pass here fails
the filter on a single triangle, every other pass with pymeshlab's verbosity on (which also leaves
the plugin's own log pointing there), and each filter gets 50 processes of 10 passes.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from concurrent.futures import ThreadPoolExecutor

import pytest

from meshlab_featreg import FILTERS
from synthetic import icosphere

PROCESSES = 50
PASSES = 10

LOOP = textwrap.dedent("""
    import sys
    import numpy as np
    import pymeshlab, meshlab_featreg
    meshlab_featreg.load()
    name, path, passes = sys.argv[1], sys.argv[2], int(sys.argv[3])
    failed = 0
    for i in range(passes):
        ms = pymeshlab.MeshSet()
        ms.set_verbosity(i % 2 == 1)
        ms.add_mesh(pymeshlab.Mesh(np.eye(3), np.array([[0, 1, 2]])))
        try:
            ms.apply_filter(name)
        except pymeshlab.PyMeshLabException:
            failed += 1
        del ms
        other = pymeshlab.MeshSet()
        other.load_new_mesh(path)
        other.compute_scalar_feature_weights_by_hinge_angle()  # a stage that logs, after the load
        del other
    print("\\nfailed", failed)  # after pymeshlab's verbose output
""")


def _loop(name: str, mesh: str, passes: int) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-P", "-c", LOOP, name, mesh, str(passes)],
        capture_output=True,
        text=True,
        timeout=300,
    )


@pytest.mark.parametrize("name", FILTERS)
def test_no_crash_after_failed_filter(name, mesh_file):
    mesh = str(mesh_file(*icosphere(2)))
    with ThreadPoolExecutor(max_workers=2) as pool:
        runs = list(pool.map(lambda _: _loop(name, mesh, PASSES), range(PROCESSES)))
    crashed = [r for r in runs if r.returncode != 0]
    assert not crashed, (
        f"{len(crashed)} of {PROCESSES} processes crashed after {name} failed "
        f"(exit {crashed[0].returncode}):\n{crashed[0].stderr[-1500:]}"
    )
    # Each pass failed the filter: the loop tested what it claims.
    assert all(r.stdout.split()[-2:] == ["failed", str(PASSES)] for r in runs), runs[0].stdout[-500:]
