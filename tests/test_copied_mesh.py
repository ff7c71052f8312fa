"""A mesh copied into another MeshSet by pymeshlab's ``add_mesh`` after filters added attributes
to it (filters/plugin/stale_attributes.h): the copy's attributes were bound to a container that
no longer existed, and the next filter that read or wrote them crashed the process (our filters
as MeshLab's own). Each case runs in a child process, so that a crash fails the test instead of
ending the run; the copy must give what the mesh as loaded gives."""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import textwrap

import pytest

from conftest import registry_mesh

CHILD = textwrap.dedent("""
    import json, sys
    import numpy as np
    import pymeshlab, meshlab_featreg
    meshlab_featreg.load()
    path, first, second, via = sys.argv[1], sys.argv[2].split(","), sys.argv[3], sys.argv[4]
    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(path)
    for name in first:
        ms.apply_filter(name)
    if via == "extract":
        r = meshlab_featreg.extract(ms)
        print(json.dumps({"ridges": len(r.curves["convex"]), "ravines": len(r.curves["concave"])}))
        raise SystemExit(0)
    copy = pymeshlab.MeshSet()
    copy.add_mesh(ms.current_mesh(), "copy")
    if via == "compact":
        copy.current_mesh().compact()
    out = copy.apply_filter(second)
    q = copy.current_mesh().vertex_scalar_array()
    fresh = pymeshlab.MeshSet()
    fresh.load_new_mesh(path)
    ref = fresh.apply_filter(second)
    same = {k: out[k] == ref[k] for k in ref if isinstance(ref[k], (int, float, bool)) and "seconds" not in k}
    quality = bool(np.array_equal(q, fresh.current_mesh().vertex_scalar_array()))
    print(json.dumps({"same": all(same.values()), "quality": quality}))
""")

STAGE1 = "compute_scalar_feature_weights_by_hinge_angle"
ALL = "compute_feature_regions_and_curves"
CASES = [
    (STAGE1, STAGE1, "add"),
    (STAGE1, ALL, "compact"),
    (ALL, STAGE1, "add"),
    (ALL, ALL, "add"),
    (f"{STAGE1},compute_selection_raw_feature_regions", ALL, "compact"),
]


def child(*args: str) -> dict:
    p = subprocess.run(
        [sys.executable, "-c", CHILD, *args],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tempfile.gettempdir(),
        env={**__import__("os").environ, "PYTHONFAULTHANDLER": "1"},
    )
    assert p.returncode == 0, f"exit {p.returncode}: {p.stderr[-2000:]}"
    return json.loads(p.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("first,second,via", CASES)
def test_a_copied_mesh_gives_what_the_loaded_mesh_gives(first, second, via):
    out = child(str(registry_mesh("fandisk")), first, second, via)
    assert out == {"same": True, "quality": True}


def test_extract_takes_a_meshset_our_filters_ran_on():
    out = child(str(registry_mesh("fandisk")), f"{STAGE1},{ALL}", "", "extract")
    assert out["ridges"] > 0 and out["ravines"] > 0
