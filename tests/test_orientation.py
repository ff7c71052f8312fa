"""Stage 1's orientation (default outward): which way the faces point does not change the
results on any registry mesh that encloses a volume (closed, or with holes that take at most a
quarter of its area to close; filters/core/feature_weights.h). Turned inside out, each gives the
same weights, regions and curves, and the filter says it read one of the two turned."""

from __future__ import annotations

import numpy as np
import pytest

import meshlab_featreg
from conftest import REGISTRY_MESHES, id_attribute, load, registry_arrays
from meshlab_featreg.filter_scripts import shipped_script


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


def test_the_stage_filters_read_an_inside_out_mesh_as_the_all_stages_filter_does(mesh_file):
    """Stage 3 alone judges the orientation from its own mesh: the shipped chain of stage filters
    on lion-head turned inside out gives the all-stages filter's regions, curves and layers, and
    those of the mesh as given."""
    v, f = registry_arrays("lion-head")
    results = []
    for faces in (f, f[:, ::-1]):
        path = mesh_file(v, faces)
        chain = load(path)
        chain.load_filter_script(str(shipped_script("default_chain")))
        chain.apply_filter_script()
        whole = load(path)
        whole.apply_filter("compute_feature_regions_and_curves", preset=0)
        for stage, name in (("raw_region", "raw_region"), ("region", "smooth_region"), ("curve", "curve")):
            assert np.array_equal(
                id_attribute(whole, f"featreg_concave_{stage}"), id_attribute(chain, f"featreg_{name}")
            ), stage
        layers = [chain.mesh(i).vertex_matrix().copy() for i in range(1, chain.mesh_number())]
        assert all(np.array_equal(whole.mesh(i + 1).vertex_matrix(), p) for i, p in enumerate(layers))
        results.append((id_attribute(chain, "featreg_smooth_region"), layers))
    (given, given_layers), (turned, turned_layers) = results
    assert np.array_equal(given, turned) and given.max() >= 2
    assert all(np.array_equal(a, b) for a, b in zip(given_layers, turned_layers))
