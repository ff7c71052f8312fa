"""Stage 2 (raw feature regions, Eq. 2-12) through the real plugin in pymeshlab: k bumps give k
regions, the energy of Eq. 9 never increases, each term pushes the right way, noise removal,
monotonicity in T, invariance, and agreement with an independent 2D Chan-Vese reference."""

from __future__ import annotations

import numpy as np
import pymeshlab
import pytest

from conftest import REGISTRY_MESHES, load, registry_arrays, registry_mesh
from synthetic import bumpy_sphere, cube, fibonacci_directions, grid

STAGE1 = "compute_scalar_feature_weights_by_hinge_angle"
STAGE2 = "compute_selection_raw_feature_regions"
NO_NOISE_REMOVAL = dict(min_region_percent=0.0, max_hole_percent=0.0, min_region_vertices=0)


def vertex_areas(v: np.ndarray, f: np.ndarray) -> np.ndarray:
    """One third of the incident triangle areas (independent of the plugin's code)."""
    tri = np.linalg.norm(np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]), axis=1) / 2
    area = np.zeros(len(v))
    np.add.at(area, f.ravel(), np.repeat(tri / 3, 3))
    return area


def energy(u, area, inside, T, lambda1=1.0, lambda2=1.0, nu=2.0) -> float:
    """Eq. 9 with the signed threshold term, evaluated by brute force."""
    c1 = (area * u)[inside].sum() / area[inside].sum() if inside.any() else T
    c2 = (area * u)[~inside].sum() / area[~inside].sum() if (~inside).any() else T
    return float(
        (area * np.where(inside, lambda1 * (u - c1) ** 2 + nu * (T - u), lambda2 * (u - c2) ** 2)).sum()
    )


def regions(ms: pymeshlab.MeshSet, **params):
    """Apply stage 2; return (selection, region ids, level set, returned values)."""
    r = ms.apply_filter(STAGE2, **params)
    m = ms.current_mesh()
    return (
        m.vertex_selection_array().copy(),
        m.vertex_custom_scalar_attribute_array("featreg_raw_region").astype(int),
        m.vertex_custom_scalar_attribute_array("featreg_level_set").copy(),
        r,
    )


def mesh_set(v, f, quality=None) -> pymeshlab.MeshSet:
    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(v, f) if quality is None else pymeshlab.Mesh(v, f, v_scalar_array=quality))
    return ms


@pytest.fixture(scope="module")
def lion():
    """lion-head's vertices, faces and convex weights (Eq. 1 with the robust scale: a fixed,
    varied weight field for the tests of the level set's mechanics)."""
    ms = load(registry_mesh("lion-head"))
    ms.current_mesh().compact()
    ms.apply_filter(STAGE1, feature_kind=0, scale=0.0, normalization=1)
    m = ms.current_mesh()
    return m.vertex_matrix().copy(), m.face_matrix().copy(), m.vertex_scalar_array().copy()


def test_raw_feature_regions_reads_the_filter_and_skips_a_kind_without_features():
    """layers.raw_feature_regions: the filter's regions, level set and values for the convex
    edges of a cube; its concave weights are all equal (the filter refuses them), so no region."""
    from meshlab_featreg.layers import NO_RAW_STATS, raw_feature_regions

    v, f = cube(4)
    ms = mesh_set(v, f)
    ms.apply_filter(STAGE1, feature_kind=0)
    r = raw_feature_regions(ms, threshold=0.3)
    selection, region, level_set, stats = regions(
        mesh_set(v, f, ms.current_mesh().vertex_scalar_array()), threshold=0.3
    )
    assert np.array_equal(r.region, region) and np.array_equal(r.level_set, level_set)
    assert r.stats == dict(stats) and r.stats["regions"] >= 1 and np.array_equal(r.region >= 0, selection)
    ms.apply_filter(STAGE1, feature_kind=1)
    assert np.ptp(ms.current_mesh().vertex_scalar_array()) == 0
    none = raw_feature_regions(ms)
    assert none.stats == NO_RAW_STATS and np.all(none.region == -1) and np.all(none.level_set < 0)


@pytest.mark.parametrize("k", [2, 3, 5, 8])
def test_k_bumps_give_k_convex_regions_on_their_crests(mesh_file, k):
    v, f = bumpy_sphere(k, height=0.25)
    ms = load(mesh_file(v, f))
    ms.apply_filter(STAGE1, feature_kind=0)
    sel, region, _, r = regions(ms)
    assert r["regions"] == k and r["converged"]
    assert sel.mean() < 0.25  # the regions are the bumps, not the sphere
    crest = [int(np.argmax(v @ c)) for c in fibonacci_directions(k)]
    assert sorted(region[crest]) == list(range(k))  # each crest in its own region
    # Region ids are numbered by decreasing area.
    area = vertex_areas(v, f)
    sizes = [area[region == i].sum() for i in range(k)]
    assert sizes == sorted(sizes, reverse=True)


@pytest.mark.parametrize("k", [3, 6])
def test_dents_give_concave_regions(mesh_file, k):
    v, f = bumpy_sphere(k, height=-0.25)
    ms = load(mesh_file(v, f))
    ms.apply_filter(STAGE1, feature_kind=1)
    sel, region, _, r = regions(ms)
    assert r["regions"] == k
    directions = v / np.linalg.norm(v, axis=1, keepdims=True)
    deepest = [int(np.argmax(directions @ c)) for c in fibonacci_directions(k)]
    assert sorted(region[deepest]) == list(range(k))
    assert sel.mean() < 0.25


def test_faces_selected_when_their_three_vertices_are(lion):
    v, f, u = lion
    ms = mesh_set(v, f, u)
    sel, region, _, r = regions(ms)
    fsel = ms.current_mesh().face_selection_array()
    assert (fsel == sel[f].all(axis=1)).all()
    assert (sel == (region >= 0)).all() and region.max() == r["regions"] - 1
    # A selection made before is replaced, not added to: everything selected first.
    ms.set_selection_all()
    assert ms.current_mesh().face_selection_array().all()
    again, _, _, _ = regions(ms)
    assert np.array_equal(again, sel)
    assert np.array_equal(ms.current_mesh().face_selection_array(), fsel)


def test_energy_never_increases_over_the_iterations(lion):
    v, f, u = lion
    stored = mesh_set(v, f, u)
    u = stored.current_mesh().vertex_scalar_array().copy()  # the weights as pymeshlab stores them
    area = vertex_areas(v, f)
    # T and nu exact in float32: pymeshlab passes float parameters as float32.
    params = dict(threshold=0.25, nu=0.25, **NO_NOISE_REMOVAL)
    energies = []
    for iterations in (1, 2, 3, 5, 8, 16, 64, 256, 10000):
        _, _, phi, r = regions(mesh_set(v, f, u), max_iterations=iterations, **params)
        e = energy(u, area, phi > 0, 0.25, nu=0.25)
        assert r["energy_final"] == pytest.approx(e, rel=1e-9, abs=1e-12)
        energies.append(e)
    assert r["converged"]
    assert energy(u, area, u > 0.25, 0.25, nu=0.25) == pytest.approx(r["energy_initial"], rel=1e-9)
    assert all(b <= a + 1e-12 for a, b in zip(energies, energies[1:])), energies
    assert energies[-1] < energies[0] - 1e-6  # the evolution did something


def test_each_term_pushes_the_right_way(lion):
    v, f, u = lion
    T = 0.2
    candidates = u > T

    def selected(**terms):
        return regions(mesh_set(v, f, u), threshold=T, **terms, **NO_NOISE_REMOVAL)[0]

    # lambda1 alone penalises inside vertices far from c1: it only ever removes vertices.
    only_inside = selected(lambda1=1.0, lambda2=0.0, nu=0.0)
    assert not (only_inside & ~candidates).any() and only_inside.sum() < 0.5 * candidates.sum()
    # lambda2 alone penalises outside vertices far from c2, and nu alone rewards u0 > T: both
    # keep every candidate in.
    assert (selected(lambda1=0.0, lambda2=1.0, nu=0.0) == candidates).all()
    assert (selected(lambda1=0.0, lambda2=0.0, nu=1.0) == candidates).all()
    # More threshold weight keeps more of the candidates.
    weak, strong = selected(nu=0.1), selected(nu=2.0)
    assert weak.sum() < strong.sum() and not (weak & ~strong).any()


def test_specks_removed_small_holes_filled_large_kept(mesh_file):
    n = 60
    v, f = grid(n)
    x, y = v[:, 0], v[:, 1]
    q = np.zeros(len(v))
    q[np.hypot(x - 25, y - 30) <= 16] = 1.0  # a large region ...
    q[np.hypot(x - 25, y - 30) <= 1e-9] = 0.0  # ... with a one-vertex hole ...
    q[np.hypot(x - 18, y - 24) <= 4.5] = 0.0  # ... and a large hole
    q[np.hypot(x - 52, y - 52) <= 4] = 1.0  # a medium region
    speck = int(np.argmin(np.hypot(x - 52, y - 8)))
    q[speck] = 1.0  # a one-vertex speck
    ms = load(mesh_file(v, f, quality=q))
    sel, region, _, r = regions(ms, min_region_percent=0.5, max_hole_percent=0.5)
    centre = int(np.argmin(np.hypot(x - 25, y - 30)))
    hole = np.hypot(x - 18, y - 24) <= 4.5
    assert r["regions"] == 2 and r["removed_regions"] == 1 and r["filled_holes"] == 1
    assert sel[centre] and not sel[speck] and not sel[hole].any()
    assert sel[np.hypot(x - 52, y - 52) <= 4].all()
    # Without noise removal the speck stays and the hole stays open.
    sel, _, _, r = regions(load(mesh_file(v, f, quality=q)), **NO_NOISE_REMOVAL)
    assert r["regions"] == 3 and sel[speck] and not sel[centre]


@pytest.mark.parametrize("noise", [{}, NO_NOISE_REMOVAL])
def test_raising_T_never_adds_a_vertex(lion, noise):
    v, f, u = lion
    previous = None
    for T in np.linspace(0.1, 0.9, 9):
        sel = regions(mesh_set(v, f, u), threshold=float(T), **noise)[0]
        if previous is not None:
            assert not (sel & ~previous).any(), f"T = {T} added vertices"
        previous = sel


def test_T_above_every_weight_gives_no_region(lion):
    v, f, u = lion
    sel, region, _, r = regions(mesh_set(v, f, u), threshold=float(u.max()) + 0.01)
    assert r["regions"] == 0 and r["candidates"] == 0 and r["converged"]
    assert not sel.any() and (region == -1).all()


def test_same_regions_after_scaling_rotation_and_reordering(lion):
    v, f, _ = lion
    ms = mesh_set(v, f)
    ms.apply_filter(STAGE1)
    ref = regions(ms)[0]
    rot, _ = np.linalg.qr(np.random.default_rng(1).normal(size=(3, 3)))
    rot *= np.sign(np.linalg.det(rot))
    for transformed in (v * 1000.0, v * 1e-3 @ rot.T + 5.0):
        ms = mesh_set(transformed, f)
        ms.apply_filter(STAGE1)
        assert (regions(ms)[0] == ref).all()
    perm = np.random.default_rng(2).permutation(len(v))
    v2 = np.empty_like(v)
    v2[perm] = v
    ms = mesh_set(v2, perm[f])
    ms.apply_filter(STAGE1)
    assert (regions(ms)[0][perm] == ref).all()


def chan_vese_reference(
    img: np.ndarray,
    T: float,
    lambda1: float,
    lambda2: float,
    nu: float,
    dt: float,
    max_iterations: int = 200_000,
) -> np.ndarray:
    """Independent 2D Chan-Vese on pixels (unit areas) for the same energy: no length term,
    signed threshold term, only pixels above T may be inside, phi_0 = img - T, Eq. 12 with
    eps = 1, run until the partition is stationary."""
    phi = img - T
    cand = phi > 0
    for _ in range(max_iterations):
        inside = phi > 0
        c1 = img[inside].mean() if inside.any() else T
        c2 = img[~inside].mean() if (~inside).any() else T
        force = -lambda1 * (img - c1) ** 2 + lambda2 * (img - c2) ** 2 + nu * (img - T)
        phi = np.where(cand, phi + dt * force / (np.pi * (1 + phi**2)), phi)
        now = phi > 0
        pending = cand & (((force > 0) & ~now) | ((force < 0) & now))
        if (now == inside).all() and not pending.any():
            return now
    return phi > 0


def test_agrees_with_a_2d_chan_vese_reference_on_an_image(mesh_file):
    n = 80
    v, f = grid(n)
    j, i = np.mgrid[0 : n + 1, 0 : n + 1]
    rng = np.random.default_rng(7)
    img = (
        0.9 * np.exp(-((i - 25) ** 2 + (j - 30) ** 2) / 120.0)
        + 0.7 * np.exp(-((i - 58) ** 2 + (j - 55) ** 2) / 60.0)
        + 0.08 * rng.normal(size=i.shape)
    )
    params = dict(threshold=0.25, lambda1=1.0, lambda2=1.0, nu=0.3, dt=0.1)
    ms = load(mesh_file(v, f, quality=img.ravel()))
    sel, _, _, r = regions(ms, **params, **NO_NOISE_REMOVAL, max_iterations=200_000)
    ref = chan_vese_reference(
        img, params["threshold"], params["lambda1"], params["lambda2"], params["nu"], params["dt"]
    )
    agreement = (sel.reshape(img.shape) == ref).mean()
    assert r["converged"] and agreement >= 0.99, agreement
    assert ref.sum() < (img > params["threshold"]).sum()  # the Chan-Vese terms did change the result


@pytest.mark.skipif("couplingdown" not in REGISTRY_MESHES, reason="registry missing: run 'make meshes'")
def test_a_noisy_ring_along_a_small_circular_crease_keeps_its_hole_and_its_ravine():
    """The remeshed couplingdown with noise of 0.3 e: the concave band along each small circular
    crease at four of its holes (about 15 e around) leaves 13-17 vertices inside it. Filled as a
    hole (max_hole_percent 0.05, the former default), the ring became a disk whose skeleton is a
    point, and that ravine was lost (recall 0.92); kept, each ring gives a loop on its crease."""
    import meshlab_featreg
    from meshlab_featreg import analysis
    from synthetic import remeshed

    v0, f0 = registry_arrays("couplingdown")
    truth = analysis.crease_segments(v0, f0, 45.0)["concave"]
    v, f = remeshed(v0, f0, 0.8)
    e = analysis.mean_edge_length(v, f)
    noisy = analysis.add_normal_noise(v, f, 0.3, seed=1)
    recall = {}
    for hole in (0.05, None):
        r = meshlab_featreg.extract((noisy, f), **({} if hole is None else {"max_hole_percent": hole}))
        recall[hole] = analysis.precision_recall(r.curves["concave"], truth, 2 * e, e / 4)[1]
    assert recall[None] >= 0.95, recall
    assert recall[0.05] < recall[None] - 0.03, recall  # the former default loses the rings
