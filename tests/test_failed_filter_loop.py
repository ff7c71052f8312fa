"""A failed filter of the plugin leaves the process sound (filters/plugin/pymeshlab_log.h).

The loop of the field report: make a MeshSet, catch the failure of one of the plugin's filters,
free the MeshSet, then load a file into a new MeshSet and run a stage on it. Before the fix,
pymeshlab's log still pointed into the freed MeshSet and most processes died (SIGSEGV, "malloc():
smallbin double linked list corrupted", std::bad_alloc) within ten passes. Every pass here fails
the filter (on a single triangle, or on a loaded mesh after some work), every other pass with
pymeshlab's verbosity on (which also leaves the plugin's own log pointing there); each case gets 50
processes of 10 passes.
"""

from __future__ import annotations

import json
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
    import json, sys
    import numpy as np
    import pymeshlab, meshlab_featreg
    meshlab_featreg.load()
    name, path, passes, case = sys.argv[1], sys.argv[2], int(sys.argv[3]), json.loads(sys.argv[4])
    failed = 0
    for i in range(passes):
        ms = pymeshlab.MeshSet()
        ms.set_verbosity(i % 2 == 1)
        if case["on_file"]:
            ms.load_new_mesh(path)
        else:
            ms.add_mesh(pymeshlab.Mesh(np.eye(3), np.array([[0, 1, 2]])))
        for before in case["before"]:
            ms.apply_filter(before)
        try:
            ms.apply_filter(name, **case["params"])
        except pymeshlab.PyMeshLabException:
            failed += 1
        del ms
        other = pymeshlab.MeshSet()
        other.load_new_mesh(path)
        other.compute_scalar_feature_weights_by_hinge_angle()  # a stage that logs, after the load
        del other
    print("\\nfailed", failed)  # after pymeshlab's verbose output
""")


def _loop(name: str, mesh: str, passes: int, case: dict) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-P", "-c", LOOP, name, mesh, str(passes), json.dumps(case)],
        capture_output=True,
        text=True,
        timeout=300,
    )


# Failures after the filter has read the mesh and reported progress: stage 4 on a mesh without
# weights, stage 2 with a bad parameter after stage 1.
AFTER_WORK = {
    "generate_feature_curves_by_skeleton": {"before": [], "params": {}},
    "compute_selection_raw_feature_regions": {
        "before": ["compute_scalar_feature_weights_by_hinge_angle"],
        "params": {"max_iterations": 0},
    },
}


def _check(name: str, mesh: str, case: dict) -> None:
    with ThreadPoolExecutor(max_workers=2) as pool:
        runs = list(pool.map(lambda _: _loop(name, mesh, PASSES, case), range(PROCESSES)))
    crashed = [r for r in runs if r.returncode != 0]
    assert not crashed, (
        f"{len(crashed)} of {PROCESSES} processes crashed after {name} failed "
        f"(exit {crashed[0].returncode}):\n{crashed[0].stderr[-1500:]}"
    )
    # Each pass failed the filter: the loop tested what it claims.
    assert all(r.stdout.split()[-2:] == ["failed", str(PASSES)] for r in runs), runs[0].stdout[-500:]


@pytest.mark.parametrize("name", FILTERS)
def test_no_crash_after_failed_filter(name, mesh_file):
    _check(name, str(mesh_file(*icosphere(2))), {"on_file": False, "before": [], "params": {}})


@pytest.mark.parametrize("name", AFTER_WORK)
def test_no_crash_after_filter_failed_on_a_loaded_mesh(name, mesh_file):
    _check(name, str(mesh_file(*icosphere(2))), {"on_file": True, **AFTER_WORK[name]})
