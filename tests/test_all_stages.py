"""The all-stages filter compute_feature_regions_and_curves: the same result as the chain of the
four stage filters (as the shipped .mlx scripts run it), the presets of Table 2, known answers on
bumps and dents, Fig. 8's colours, invariance, and bad input in child processes."""

from __future__ import annotations

import numpy as np
import pymeshlab
import pytest

from conftest import id_attribute, load, registry_mesh, run_isolated
from meshlab_featreg import palette
from meshlab_featreg.filter_scripts import SHIPPED_SCRIPTS, chain_steps, shipped_script
from meshlab_featreg.presets import PRESET_ORDER, PRESETS
from synthetic import bumpy_sphere, cube, extruded_polygon, fibonacci_directions, with_spikes

ALL = "compute_feature_regions_and_curves"
CUSTOM = len(PRESET_ORDER)
# The package's palette: the test checks that the plugin paints these.
RED, BLUE, PURPLE, GREY = palette.REGION["convex"], palette.REGION["concave"], palette.BOTH, palette.SURFACE


def _mesh_set(vertices, faces) -> pymeshlab.MeshSet:
    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(vertices, faces))
    return ms


def _layers(ms: pymeshlab.MeshSet) -> list[np.ndarray]:
    return [
        ms.mesh(i).vertex_matrix().copy() if ms.mesh(i).vertex_number() else np.zeros((0, 3))
        for i in range(1, ms.mesh_number())
    ]


@pytest.mark.parametrize("script", list(SHIPPED_SCRIPTS))
def test_shipped_script_matches_all_stages_filter(script):
    """Replaying a shipped script (eight stage filters) gives the layers, regions and curves of
    the all-stages filter with the script's preset."""
    mesh = registry_mesh("lion-head")
    chain = load(mesh)
    chain.load_filter_script(str(shipped_script(script)))
    chain.apply_filter_script()
    whole = load(mesh)
    r = whole.apply_filter(ALL, preset=PRESET_ORDER.index(SHIPPED_SCRIPTS[script]))

    assert chain.mesh_number() == whole.mesh_number() == 5
    for got, expected in zip(_layers(whole), _layers(chain)):
        assert got.shape == expected.shape and np.array_equal(got, expected)
    # The chain leaves the concave stage attributes; the filter has one per kind.
    for stage, name in (("raw_region", "raw_region"), ("region", "smooth_region"), ("curve", "curve")):
        got = id_attribute(whole, f"featreg_concave_{stage}")
        assert np.array_equal(got, id_attribute(chain, f"featreg_{name}")), stage
    assert r["convex_regions"] > 5 and r["concave_regions"] > 2 and r["convex_curves"] >= 5  # not empty
    # Convex regions: ids on the boundary layer equal the region ids of the filter's attribute.
    convex_ids = set(np.unique(id_attribute(whole, "featreg_convex_region"))) - {-1}
    assert set(np.unique(np.rint(whole.mesh(1).vertex_scalar_array()).astype(int))) == convex_ids


def test_shipped_scripts_hold_their_presets():
    """Each script's Table 2 values are its preset's, the rest the filters' defaults."""
    import xml.etree.ElementTree as ET

    for script, preset in SHIPPED_SCRIPTS.items():
        filters = ET.parse(shipped_script(script)).getroot().findall("filter")
        steps = chain_steps(preset)
        assert len(filters) == len(steps) == 8
        for flt, (_, params) in zip(filters, steps):
            values = {p.get("name"): p.get("value") for p in flt.iter("Param")}
            values = {k: v == "true" if v in ("true", "false") else float(v) for k, v in values.items()}
            for name, value in params.items():
                assert values[name] == pytest.approx(value, rel=1e-6), (script, name)


@pytest.mark.parametrize("index, name", list(enumerate(PRESET_ORDER)))
def test_presets_are_table_2(index, name):
    ms = _mesh_set(*bumpy_sphere(4, subdivisions=4))
    r = ms.apply_filter(ALL, preset=index)
    for param, value in PRESETS[name].items():
        assert r[param] == pytest.approx(value, rel=1e-6), param


def test_custom_preset_uses_given_values():
    ms = _mesh_set(*bumpy_sphere(4, subdivisions=4))
    r = ms.apply_filter(ALL, preset=CUSTOM, threshold=0.5, alpha=0.3, omega=0.7)
    assert (r["threshold"], r["alpha"], r["omega"]) == pytest.approx((0.5, 0.3, 0.7), rel=1e-6)


@pytest.mark.parametrize("k", [3, 6])
def test_k_bumps_give_k_convex_regions_each_with_a_ridge(k):
    v, f = bumpy_sphere(k)
    ms = _mesh_set(v, f)
    r = ms.apply_filter(ALL)
    assert r["convex_regions"] == k
    region = id_attribute(ms, "featreg_convex_region")
    # The vertex nearest each bump's top is inside a region, and the k tops are in k regions.
    tops = [int(np.argmax(v @ d)) for d in fibonacci_directions(k)]
    assert all(region[t] >= 0 for t in tops) and len({region[t] for t in tops}) == k
    # A round region gives one short curve or none: no more ridges than bumps. Without the
    # minimum curve length, every region has its curve.
    assert r["convex_curves"] <= k
    ms = _mesh_set(v, f)
    r = ms.apply_filter(ALL, min_curve_length=0.0, min_curve_aspect=0.0)
    curve = id_attribute(ms, "featreg_convex_curve")
    assert r["convex_curves"] >= k
    assert len({region[i] for i in np.flatnonzero(curve >= 0)}) == k  # every region has a curve


@pytest.mark.parametrize("k", [3, 10])
def test_noisy_bumps_give_k_regions_and_no_more_ridges(k):
    # Noise of 0.2 mean edge lengths along the normals, not denoised: each bump's top is a round
    # region with a ragged border, whose skeleton is a star winding between its lobes; the
    # diameter rule of min_curve_aspect drops it, which the other rules alone did not. (Denoised,
    # as by default, the tops are round and give no curve either way.)
    from meshlab_featreg.analysis import add_normal_noise

    v, f = bumpy_sphere(k, subdivisions=6)
    v = add_normal_noise(v, f, 0.2, seed=2)
    for denoise in (0, -1):
        r = _mesh_set(v, f).apply_filter(ALL, denoise_iterations=denoise)
        assert r["convex_regions"] == k
        assert r["convex_curves"] <= k
    loose = _mesh_set(v, f).apply_filter(ALL, min_curve_aspect=0.0, denoise_iterations=0)
    assert loose["convex_curves"] > k


def test_dents_give_concave_regions():
    k = 4
    v, f = bumpy_sphere(k, height=-0.25)
    ms = _mesh_set(v, f)
    r = ms.apply_filter(ALL)
    assert r["concave_regions"] == k
    region = id_attribute(ms, "featreg_concave_region")
    bottoms = [
        int(np.argmin(np.linalg.norm(v - d, axis=1) + 10 * (np.linalg.norm(v, axis=1))))
        for d in fibonacci_directions(k)
    ]
    assert len({region[b] for b in bottoms} - {-1}) == k


def test_colours_selection_and_layers():
    ms = _mesh_set(*extruded_polygon("cross", cell=12))  # convex rims, concave reflex corners
    ms.apply_filter(ALL)
    m = ms.current_mesh()
    assert ms.current_mesh_id() == 0
    convex = id_attribute(ms, "featreg_convex_region") >= 0
    concave = id_attribute(ms, "featreg_concave_region") >= 0
    assert convex.any() and concave.any()
    rgb = np.rint(m.vertex_color_matrix()[:, :3] * 255).astype(int)
    expected = np.where(
        (convex & concave)[:, None],
        PURPLE,
        np.where(convex[:, None], RED, np.where(concave[:, None], BLUE, GREY)),
    )
    assert np.array_equal(rgb, expected)
    assert np.array_equal(m.vertex_selection_array(), convex | concave)
    labels = [ms.mesh(i).label() for i in range(1, ms.mesh_number())]
    assert [s.split(" ", 1)[1] if " " in s else s for s in labels] == [
        "convex boundaries",
        "ridges",
        "concave boundaries",
        "ravines",
    ]
    # Named after the mesh without its extension (MeshLab's layer panel cuts a label at its
    # last dot), other dots made underscores.
    named = pymeshlab.MeshSet()
    named.add_mesh(pymeshlab.Mesh(*extruded_polygon("cross", cell=12)), "part.v2.off")
    named.apply_filter(ALL)
    assert [named.mesh(i).label() for i in range(1, named.mesh_number())] == [
        "part_v2 convex boundaries",
        "part_v2 ridges",
        "part_v2 concave boundaries",
        "part_v2 ravines",
    ]
    # Quality = the convex weights, as stage 1 of the first kind leaves it.
    assert m.vertex_scalar_array() == pytest.approx(
        m.vertex_custom_scalar_attribute_array("featreg_convex_weight")
    )


def test_one_kind_only():
    ms = _mesh_set(*extruded_polygon("cross", cell=12))
    r = ms.apply_filter(ALL, feature_kinds=2)
    assert ms.mesh_number() == 3 and "ravines" in ms.mesh(2).label()
    assert "convex_regions" not in r and r["concave_regions"] > 0


def test_convex_polytope_has_no_concave_feature():
    """A subdivided cube: convex regions along the edges, and no concave region, not an error."""
    ms = _mesh_set(*cube(6))
    r = ms.apply_filter(ALL)
    assert r["convex_regions"] >= 1 and r["concave_raw_regions"] == 0 and r["concave_regions"] == 0
    assert ms.mesh_number() == 5 and ms.mesh(3).vertex_number() == 0  # empty concave layers
    assert (id_attribute(ms, "featreg_concave_region") == -1).all()


def _partition(labels: np.ndarray) -> set[frozenset[int]]:
    return {frozenset(np.flatnonzero(labels == r).tolist()) for r in np.unique(labels) if r >= 0}


def _everything(ms: pymeshlab.MeshSet) -> list[np.ndarray]:
    """The weights, selection, per-kind attributes and layers the all-stages filter left."""
    m = ms.mesh(0)
    out = [m.vertex_scalar_array().copy(), m.vertex_selection_array().copy(), *_layers(ms)]
    for kind in ("convex", "concave"):
        out += [id_attribute(ms, f"featreg_{kind}_{stage}") for stage in ("raw_region", "region", "curve")]
    return out


def test_results_do_not_depend_on_the_runs_before():
    """The plugin keeps memory between runs for the next (core/scratch.h): a mesh gives the same
    results, to the bit, after runs on a larger and a smaller mesh as on its first run."""
    mesh = registry_mesh("lion-head")
    first = load(mesh)
    first.apply_filter(ALL)
    for vertices, faces in (bumpy_sphere(6, subdivisions=6), bumpy_sphere(3, subdivisions=4)):
        _mesh_set(vertices, faces).apply_filter(ALL)
    again = load(mesh)
    again.apply_filter(ALL)
    for got, expected in zip(_everything(again), _everything(first), strict=True):
        assert got.shape == expected.shape and np.array_equal(got, expected)


def test_invariant_under_scaling_rotation_and_reordering():
    v, f = bumpy_sphere(5)
    ms = _mesh_set(v, f)
    ms.apply_filter(ALL)
    base = {k: _partition(id_attribute(ms, f"featreg_{k}_region")) for k in ("convex", "concave")}

    rng = np.random.default_rng(3)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    q *= np.sign(np.linalg.det(q))  # a rotation, not a reflection
    perm = rng.permutation(len(v))
    inverse = np.argsort(perm)
    moved = _mesh_set((7.5 * v @ q.T)[perm], inverse[f])
    moved.apply_filter(ALL)
    for k in ("convex", "concave"):
        labels = id_attribute(moved, f"featreg_{k}_region")[inverse]  # back to the original order
        assert _partition(labels) == base[k], k


@pytest.mark.parametrize(
    "params, expected",
    [
        (dict(preset=1, alpha=0.3), 'preset "Venus" sets alpha = 0.25'),
        (dict(preset=0, threshold=0.55), "threshold"),
        (dict(alpha=1.5), "alpha must be in [0, 1]"),
        (dict(omega=-0.1), "omega must be in [0, 1]"),
        (dict(dt=0.0), "dt must be > 0"),
    ],
)
def test_bad_parameters_are_refused(mesh_file, params, expected):
    run = run_isolated(mesh_file(*bumpy_sphere(3, subdivisions=3)), ALL, **params)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.error and expected in run.error, (run.error, run.result)


@pytest.mark.parametrize("params", [dict(preset=9), dict(feature_kinds=3)])
def test_out_of_range_choices_are_refused(mesh_file, params):
    run = run_isolated(mesh_file(*bumpy_sphere(3, subdivisions=3)), ALL, **params)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.error, run.result


def test_point_cloud_and_empty_mesh_are_refused(mesh_file):
    v, _ = bumpy_sphere(3, subdivisions=2)
    cloud = run_isolated(mesh_file(v, None), ALL)
    assert cloud.returncode == 0, cloud.stderr[-2000:]
    assert cloud.error and "no faces" in cloud.error.lower()
    empty = run_isolated(None, ALL)
    assert empty.returncode == 0, empty.stderr[-2000:]
    assert empty.error and "empty" in empty.error.lower()


def test_layer_colours_are_the_palettes():
    """The plugin paints the boundary and curve layers in the package's palette."""
    ms = load(registry_mesh("lion-head"))
    ms.apply_filter(ALL)
    for i in range(1, ms.mesh_number()):
        layer = ms.mesh(i)
        label = layer.label()
        kind = "convex" if ("convex" in label or label.endswith("ridges")) else "concave"
        want = palette.DARK[kind] if "boundaries" in label else palette.CURVE[kind]
        colours = np.unique(np.rint(layer.vertex_color_matrix()[:, :3] * 255).astype(int), axis=0)
        assert colours.tolist() == [list(want)], label


def _spiky_bunny() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """bunny00 (a scan of 37,706 vertices), clean and with 40 spikes of 6 e (seeded), and the
    spikes' vertices."""
    ms = load(registry_mesh("bunny00"))
    v, f = ms.current_mesh().vertex_matrix(), ms.current_mesh().face_matrix()
    w, spikes = with_spikes(v, f, 40, 6.0)
    return v, w, f, spikes


def test_curves_do_not_run_up_spikes():
    """bunny00 with 40 spikes of 6 e: stages 2-4 take the spikes stage 1 found on the surface of
    their neighbours, so the ridges and ravines are the clean mesh's (7 and 14, of the same
    lengths; stage 1 finds all 40 spikes) and none passes near a spike's tip; when only stage 1
    took them so, 10 ridges, and measured as they are, 21 / 21 regions (8 / 12 clean), 9 ridges
    and 6 ravines."""
    import meshlab_featreg
    from meshlab_featreg import analysis

    v, w, f, spikes = _spiky_bunny()
    e = analysis.mean_edge_length(v, f)
    clean = meshlab_featreg.extract((v, f))
    r = meshlab_featreg.extract((w, f))
    assert r.stats["convex"]["weights"]["spike_vertices"] >= 36
    for kind in ("convex", "concave"):
        assert len(r.curves[kind]) == len(clean.curves[kind]), kind
        lengths = sorted(np.linalg.norm(np.diff(c, axis=0), axis=1).sum() for c in r.curves[kind])
        expected = sorted(np.linalg.norm(np.diff(c, axis=0), axis=1).sum() for c in clean.curves[kind])
        assert np.allclose(lengths, expected, rtol=0.1, atol=e), kind
        points = np.concatenate(r.curves[kind])
        tips = w[spikes]
        assert np.min(np.linalg.norm(points[:, None, :] - tips[None, :, :], axis=2)) > 2 * e, kind


def test_stage_filters_take_stage_one_spikes_as_the_all_stages_filter_does():
    """The stage filters, one after the other, read the spikes that stage 1 marked
    (featreg_spike) and give the layers of the all-stages filter on the spiky bunny."""
    v, w, f, spikes = _spiky_bunny()
    chain = _mesh_set(w, f)
    chain.load_filter_script(str(shipped_script("default_chain")))
    chain.apply_filter_script()
    marked = chain.mesh(0).vertex_custom_scalar_attribute_array("featreg_spike")
    assert np.isin(np.nonzero(marked)[0], spikes).all() and np.count_nonzero(marked) >= 36
    whole = _mesh_set(w, f)
    whole.apply_filter(ALL)
    assert chain.mesh_number() == whole.mesh_number() == 5
    for got, expected in zip(_layers(whole), _layers(chain)):
        assert got.shape == expected.shape and np.allclose(got, expected, atol=0, rtol=0)
    assert np.array_equal(whole.mesh(0).vertex_custom_scalar_attribute_array("featreg_spike"), marked)


def test_spikes_of_three_vertices_are_found_in_rounds():
    """bunny00 with 20 spikes of three vertices (a vertex and two of its neighbours raised by 4 e
    together): stage 1 looks again once the spikes it found are on the surface, and finds 55 of the
    60 vertices (44 in one round), no other, and the regions are within one of the clean scan's
    (9 / 13 against 8 / 12; 11 / 16 in one round)."""
    import meshlab_featreg

    ms = load(registry_mesh("bunny00"))
    v, f = ms.current_mesh().vertex_matrix(), ms.current_mesh().face_matrix()
    w, moved = with_spikes(v, f, 20, 4.0, seed=4, size=3)
    clean = meshlab_featreg.extract((v, f)).counts()
    ms = _mesh_set(w, f)
    ms.apply_filter(ALL)
    marked = np.nonzero(ms.current_mesh().vertex_custom_scalar_attribute_array("featreg_spike"))[0]
    assert len(marked) >= 50 and np.isin(marked, moved).all()
    c = meshlab_featreg.extract((w, f)).counts()
    for kind in ("convex", "concave"):
        assert abs(c[kind]["regions"] - clean[kind]["regions"]) <= 1, kind
