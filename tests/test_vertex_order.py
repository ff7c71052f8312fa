"""Results do not depend on the numbering of the mesh: permuting the vertices and the faces and
rotating each face's corners gives the same results, up to relabelling, on every registry mesh
(the filters run on a canonical numbering, filters/core/canonical_order.h)."""

from __future__ import annotations

import numpy as np
import pytest

import meshlab_featreg
from conftest import REGISTRY_MESHES, registry_arrays


def _renumbered(v: np.ndarray, f: np.ndarray, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(vertices, faces, p): new vertex i is old vertex p[i]; faces shuffled, corners rotated."""
    rng = np.random.default_rng(seed)
    p = rng.permutation(len(v))
    new_index = np.argsort(p)
    faces = new_index[f][rng.permutation(len(f))]
    shift = rng.integers(0, 3, len(faces))
    faces = np.take_along_axis(faces, (np.arange(3)[None, :] + shift[:, None]) % 3, axis=1)
    return v[p], faces, p


@pytest.mark.skipif(not REGISTRY_MESHES, reason="registry meshes missing: run 'make meshes'")
@pytest.mark.parametrize("name", REGISTRY_MESHES)
def test_results_do_not_depend_on_the_numbering(name):
    v, f = registry_arrays(name)
    base = meshlab_featreg.extract((v, f))
    vp, fp, p = _renumbered(v, f, seed=len(name))
    moved = meshlab_featreg.extract((vp, fp))
    for kind in base.kinds:
        assert np.array_equal(moved.weights[kind], base.weights[kind][p]), kind
        for field in ("raw_regions", "regions", "curve_ids"):
            assert np.array_equal(getattr(moved, field)[kind], getattr(base, field)[kind][p]), (kind, field)
        for field in ("boundaries", "curves"):
            a, b = getattr(base, field)[kind], getattr(moved, field)[kind]
            assert len(a) == len(b) and all(np.array_equal(x, y) for x, y in zip(a, b)), (kind, field)
