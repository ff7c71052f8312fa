"""Stage 1's orientation (default outward): which way the faces point does not change the
results on any registry mesh that encloses a volume (closed, or with holes that take at most a
quarter of its area to close; filters/core/feature_weights.h). Turned inside out, each gives the
same weights, regions and curves, and the filter says it read one of the two turned."""

from __future__ import annotations

import numpy as np
import pytest

import meshlab_featreg
from conftest import REGISTRY_MESHES, registry_arrays


@pytest.mark.skipif(not REGISTRY_MESHES, reason="registry meshes missing: run 'make meshes'")
@pytest.mark.parametrize("name", REGISTRY_MESHES)
def test_results_do_not_depend_on_which_way_the_faces_point(name):
    v, f = registry_arrays(name)
    given, turned = meshlab_featreg.extract((v, f)), meshlab_featreg.extract((v, f[:, ::-1]))
    assert given.turned != turned.turned
    for kind in given.kinds:
        assert np.allclose(turned.weights[kind], given.weights[kind], rtol=0, atol=1e-9), kind
        for field in ("raw_regions", "regions", "curve_ids"):
            assert np.array_equal(getattr(turned, field)[kind], getattr(given, field)[kind]), (kind, field)
        a, b = given.curves[kind], turned.curves[kind]
        assert len(a) == len(b) and all(np.allclose(x, y, rtol=0, atol=1e-9) for x, y in zip(a, b)), kind
