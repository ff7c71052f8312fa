"""Stage 1 (feature weights, Eq. 1) through the real plugin in pymeshlab: exact answers on boxes
and prisms, open meshes, invariance under similarity transforms and vertex reordering."""

from __future__ import annotations

import numpy as np
import pytest

import meshlab_featreg
from conftest import PYMESHLAB_SAMPLES, load, registry_mesh
from synthetic import (
    bumpy_sphere,
    cube,
    cut_sphere,
    filleted_cylinder,
    icosphere,
    l_prism,
    torus,
    with_blobs,
    with_holes,
    with_spikes,
)

FILTER = "compute_scalar_feature_weights_by_hinge_angle"
RADIANS = dict(normalization=0, scale=0.0)  # Eq. 1 as printed
CONVEX, CONCAVE = 0, 1


def weights(ms, **params):
    result = ms.apply_filter(FILTER, **params)
    m = ms.current_mesh()
    return (
        m.vertex_scalar_array().copy(),
        m.vertex_custom_scalar_attribute_array("featreg_convex_weight").copy(),
        m.vertex_custom_scalar_attribute_array("featreg_concave_weight").copy(),
        result,
    )


def test_every_cube_vertex_has_convex_weight_half_pi(mesh_file):
    ms = load(mesh_file(*cube(1)))
    q, convex, concave, r = weights(ms, feature_kind=CONVEX, **RADIANS)
    assert q == pytest.approx(np.full(8, np.pi / 2), abs=1e-12)
    assert convex == pytest.approx(q, abs=0)
    assert concave == pytest.approx(np.zeros(8), abs=1e-12)  # face diagonals are flat
    assert r["max_weight"] == pytest.approx(np.pi / 2) and r["border_edges"] == 0


def test_cube_from_pymeshlab_samples():
    ms = load(PYMESHLAB_SAMPLES / "cube.obj")
    q, *_ = weights(ms, **RADIANS)
    assert q == pytest.approx(np.full(len(q), np.pi / 2), abs=1e-6)


def test_subdivided_cube_flat_interior_vertices_are_zero(mesh_file):
    n = 4
    v, f = cube(n)
    ms = load(mesh_file(v, f))
    q, *_ = weights(ms, **RADIANS)
    on_box_edge = ((v == 0) | (v == n)).sum(axis=1) >= 2
    assert q[on_box_edge] == pytest.approx(np.full(on_box_edge.sum(), np.pi / 2), abs=1e-12)
    assert q[~on_box_edge] == pytest.approx(np.zeros((~on_box_edge).sum()), abs=1e-12)
    assert (~on_box_edge).sum() == 6 * (n - 1) ** 2


def test_reflex_edge_of_l_prism_has_concave_weight_half_pi(mesh_file):
    v, f = l_prism(2)
    ms = load(mesh_file(v, f))
    q, convex, concave, _ = weights(ms, feature_kind=CONCAVE, **RADIANS)
    reflex = (v[:, 0] == 2) & (v[:, 1] == 2)
    assert reflex.sum() == 3  # the reflex edge is subdivided in two
    assert q == pytest.approx(concave, abs=0)
    assert q[reflex] == pytest.approx(np.full(3, np.pi / 2), abs=1e-12)
    assert q[~reflex].max() <= 1e-12
    assert ms.current_mesh().vertex_custom_scalar_attribute_array(
        "featreg_convex_weight"
    ).max() == pytest.approx(np.pi / 2)


def test_open_mesh_cut_sphere(mesh_file):
    v, f = cut_sphere(3)
    ms = load(mesh_file(v, f))
    q, convex, concave, r = weights(ms, **RADIANS)
    edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    assert r["border_edges"] == (counts == 1).sum() > 0
    assert r["interior_edges"] == (counts == 2).sum()
    # Every edge of a sphere is convex: positive convex weights, negative concave weights.
    assert convex.min() > 0 and concave.max() < 0
    assert np.isfinite(q).all() and r["vertices_without_hinge"] == 0


def test_robust_scale_is_a_percentile_and_clamps(mesh_file):
    ms = load(PYMESHLAB_SAMPLES / "bunny.obj")
    _, rad_convex, rad_concave, _ = weights(ms, **RADIANS)
    _, convex, concave, r = weights(ms, normalization=1, percentile=90, scale=0.0)
    mag = np.maximum(np.abs(rad_convex), np.abs(rad_concave))
    k = int(np.ceil(0.9 * len(mag))) - 1
    assert r["scale"] == pytest.approx(np.sort(mag)[k], rel=1e-12)
    assert convex == pytest.approx(np.clip(rad_convex / r["scale"], -1, 1), abs=1e-12)
    assert concave.min() >= -1 and convex.max() == pytest.approx(1.0)


def test_returned_summary_matches_quality():
    ms = load(PYMESHLAB_SAMPLES / "bunny.obj")
    q, *_, r = weights(ms, feature_kind=CONCAVE)
    assert (r["min_weight"], r["max_weight"], r["mean_weight"]) == pytest.approx((q.min(), q.max(), q.mean()))


def test_bound_method_matches_apply_filter():
    ms = load(PYMESHLAB_SAMPLES / "bunny.obj")
    r = ms.compute_scalar_feature_weights_by_hinge_angle(feature_kind=CONVEX)
    assert r["max_weight"] == pytest.approx(ms.current_mesh().vertex_scalar_array().max())


def _rotation(seed: int) -> np.ndarray:
    q, _ = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    return q * np.sign(np.linalg.det(q))  # a proper rotation


@pytest.mark.parametrize("normalization", [0, 1, 2])
def test_invariant_under_scaling_rotation_and_reordering(mesh_file, normalization):
    path = registry_mesh("lion-head")
    ms = load(path)
    m = ms.current_mesh()
    m.compact()  # the OFF reader leaves deleted vertices behind
    v, f = m.vertex_matrix(), m.face_matrix()
    _, c0, k0, _ = weights(load(mesh_file(v, f)), normalization=normalization)

    for scale in (1e-3, 1e3):
        _, c1, k1, _ = weights(
            load(mesh_file(v * scale @ _rotation(scale > 1).T + 7.0, f)), normalization=normalization
        )
        assert c1 == pytest.approx(c0, abs=1e-7) and k1 == pytest.approx(k0, abs=1e-7)

    perm = np.random.default_rng(3).permutation(len(v))  # new index of old vertex i is perm[i]
    v2 = np.empty_like(v)
    v2[perm] = v
    _, c2, k2, _ = weights(load(mesh_file(v2, perm[f])), normalization=normalization)
    assert c2[perm] == pytest.approx(c0, abs=1e-12) and k2[perm] == pytest.approx(k0, abs=1e-12)


def test_unreferenced_vertices_get_zero_and_change_nothing(mesh_file):
    v, f = icosphere(2)
    _, c0, k0, _ = weights(load(mesh_file(v, f)))
    extra = np.vstack([v, [[3.0, 0, 0], [0, 3.0, 0]]])
    _, c1, k1, r = weights(load(mesh_file(extra, f)))
    assert r["vertices_without_hinge"] == 2
    assert c1[-2:] == pytest.approx([0, 0]) and k1[-2:] == pytest.approx([0, 0])
    assert c1[:-2] == pytest.approx(c0, abs=1e-12) and k1[:-2] == pytest.approx(k0, abs=1e-12)


def test_after_deleting_vertices_in_meshlab(mesh_file):
    """Vertices deleted by MeshLab's own filters are skipped; the rest is an open mesh."""
    v, f = icosphere(3)
    ms = load(mesh_file(v, f))
    ms.compute_selection_by_condition_per_vertex(condselect="z > 0.6")
    ms.meshing_remove_selected_vertices()
    kept = v[v[:, 2] <= 0.6]
    _, c, _, r = weights(ms, **RADIANS)
    assert ms.current_mesh().vertex_number() == len(kept) == len(c)
    assert r["border_edges"] > 0 and c.min() > 0


def test_noise_free_cad_mesh_gets_eq1_at_the_default_scale(mesh_file):
    # 150 of the 218 vertices of a 6 x 6 x 6 cube lie inside its flat faces: a noise-free CAD
    # mesh, so the default scale gives way to Eq. 1 (eq1_on_clean_cad).
    v, f = cube(6)
    ms = load(mesh_file(v, f))
    q, convex, concave, r = weights(ms)
    assert r["scale_used"] == 0 and r["radius"] == 0
    assert r["flat_share"] == pytest.approx(150 / 218)
    q0, convex0, concave0, _ = weights(ms, scale=0.0)
    assert np.array_equal(q, q0) and np.array_equal(convex, convex0) and np.array_equal(concave, concave0)
    # Off, the ball applies and spreads the rims' weight into the faces.
    qb, *_, rb = weights(ms, eq1_on_clean_cad=False)
    assert rb["scale_used"] == 2.5 and rb["radius"] > 0
    assert np.count_nonzero(qb > 0.1) > np.count_nonzero(q > 0.1)
    # Noise of a thousandth of an edge bends every edge: the ball again.
    rng = np.random.default_rng(5)
    noisy = load(mesh_file(v + rng.normal(0, 1e-3, v.shape), f))
    *_, rn = weights(noisy)
    assert rn["scale_used"] == 2.5 and rn["flat_share"] < 0.2


def test_the_rims_of_a_thin_wall_stay_apart():
    # A wall 2 cells thick: its two rims along each long side are 1.7 mean edge lengths apart,
    # closer than the ball's radius. Eq. 1 (the default on this noise-free mesh) keeps a ridge on
    # each rim; the ball merges the rims into one band whose curve runs between them.
    from meshlab_featreg import analysis
    from synthetic import voxel_surface

    v, f = voxel_surface({(i, j, k) for i in range(24) for j in range(2) for k in range(12)})
    e = analysis.mean_edge_length(v, f)
    truth = analysis.crease_segments(v, f, 45.0)["convex"]
    offsets = {}
    for eq1 in (True, False):
        r = meshlab_featreg.extract((v, f), eq1_on_clean_cad=eq1)
        precision, recall = analysis.precision_recall(r.curves["convex"], truth, e, e / 4)
        offsets[eq1] = analysis.median_offset(r.curves["convex"], truth, e / 4) / e
        if eq1:
            assert precision >= 0.98 and recall >= 0.9
    assert offsets[True] < 0.1 < 0.5 < offsets[False]


@pytest.mark.parametrize(
    "name, mesh",
    [
        ("a torus of 64 x 24 vertices", torus(64, 24, minor=0.3)),
        ("a cylinder with filleted rims", filleted_cylinder()),
    ],
)
def test_a_coarse_smooth_shape_has_no_feature(name, mesh):
    # The ball of 2.5 mean edge lengths spans the torus's tube and the fillets, so it bends 0.8-2.3
    # rad everywhere, all alike: the unit is 4 times the median, above the 2.4 rad that caps it
    # elsewhere (with the cap, the torus's outer equator was a ridge and the cylinder one region).
    r = meshlab_featreg.extract(mesh)
    weights = r.stats["convex"]["weights"]
    assert weights["scale_used"] == 2.5 and weights["scale"] > 3.0, name
    for kind in r.kinds:
        assert r.counts()[kind]["regions"] == 0 and not r.curves[kind], (name, kind)


def test_denoise_iterations_measure_a_denoised_copy(mesh_file):
    """denoise_iterations: the weights of a noisy bumpy sphere are those of a denoised copy (the
    noise's bending falls, the mesh does not move), reported in the filter's values; invariant
    under scaling, rotation and reordering; nothing changes at 0 iterations."""
    from meshlab_featreg import analysis
    from synthetic import bumpy_sphere

    v, f = bumpy_sphere(6, subdivisions=5)
    v = analysis.add_normal_noise(v, f, 0.3, seed=4)
    ms = load(mesh_file(v, f))
    q0, c0, k0, r0 = weights(ms, normalization=0, denoise_iterations=0)
    _, c1, k1, r1 = weights(ms, normalization=0, denoise_iterations=10)
    assert r0["denoise_iterations_used"] == 0 and r1["denoise_iterations_used"] == 10
    assert np.array_equal(ms.current_mesh().vertex_matrix(), v)  # the mesh itself is not changed
    assert r1["radius"] == r0["radius"]
    # The signed bending, convex - concave, scatters with the noise about the sphere's own.
    assert np.std(c1 - k1) < 0.6 * np.std(c0 - k0)
    assert np.array_equal(weights(ms, normalization=0, denoise_iterations=0)[0], q0)

    q, *_ = weights(load(mesh_file(v * 1e3 @ _rotation(True).T + 7.0, f)), denoise_iterations=10)
    qd, *_ = weights(ms, denoise_iterations=10)
    assert q == pytest.approx(qd, abs=1e-7)
    perm = np.random.default_rng(3).permutation(len(v))
    v2 = np.empty_like(v)
    v2[perm] = v
    q2, *_ = weights(load(mesh_file(v2, perm[f])), denoise_iterations=10)
    assert q2[perm] == pytest.approx(qd, abs=1e-9)


def test_denoising_is_automatic_on_strong_noise_only(mesh_file):
    """The default denoise_iterations (-1) denoises a bumpy sphere with noise of 0.1 and 0.3 e,
    exactly as 10 iterations given would, and leaves it as it is when clean and with 0.04 e; a
    noisy CAD part's copy, flat again, is denoised too (the extruded cross at 0.2 e). The noise
    level the filter reports grows with the noise, and is not measured (-1) where the hinge angles
    are too small for such noise."""
    from meshlab_featreg import analysis
    from synthetic import bumpy_sphere, extruded_polygon, remeshed

    v, f = bumpy_sphere(6, subdivisions=5)
    levels, used = [], []
    for amplitude in (0.0, 0.04, 0.1, 0.3):
        ms = load(mesh_file(analysis.add_normal_noise(v, f, amplitude, seed=4), f))
        q, _, _, r = weights(ms)
        levels.append(r["noise_level"])
        used.append(r["denoise_iterations_used"])
        explicit = 10 if amplitude >= 0.1 else 0
        assert np.array_equal(weights(ms, denoise_iterations=explicit)[0], q)
    assert used == [0, 0, 10, 10]
    assert levels[0] == -1 and levels[1] < 0.07 < levels[2] < levels[3] < 0.3
    v, f = remeshed(*extruded_polygon("cross"), 1.2)
    q, _, _, r = weights(load(mesh_file(analysis.add_normal_noise(v, f, 0.2, seed=3), f)))
    assert r["denoise_iterations_used"] == 10 and 0.15 < r["noise_level"] < 0.21


def test_noisy_bumps_keep_their_clean_regions():
    """A sphere with 6 bumps (10,242 vertices) with noise of 0.1, 0.15, 0.2 and 0.3 e: denoised,
    and with 0.6 of the mesh's noise level in the unit, its 6 convex regions overlap the clean
    mesh's with IoU 0.95 / 0.94 / 0.93 / 0.89 when measured (0.85 / 0.80 / 0.72 / 0.55 when only
    0.3 e was denoised and the copy's unit kept the whole noise level: the regions shrank to the
    bumps' tops, with ragged borders), with no ridge, ravine or concave region."""
    from meshlab_featreg import analysis
    from synthetic import bumpy_sphere

    v, f = bumpy_sphere(6, subdivisions=5)
    clean = meshlab_featreg.extract((v, f)).regions["convex"] >= 0
    for amplitude, least in ((0.1, 0.9), (0.15, 0.88), (0.2, 0.85), (0.3, 0.8)):
        r = meshlab_featreg.extract((analysis.add_normal_noise(v, f, amplitude, seed=5), f))
        c = r.counts()
        assert (c["convex"]["regions"], c["concave"]["regions"]) == (6, 0), amplitude
        assert len(r.curves["convex"]) == len(r.curves["concave"]) == 0, amplitude
        noisy = r.regions["convex"] >= 0
        assert (noisy & clean).sum() / (noisy | clean).sum() >= least, amplitude


def test_one_radius_gives_a_decimated_scan_the_same_regions():
    """radius: one ball in the mesh's units for lion-head and its quadric decimation to half its
    faces (larger triangles where it is flat): their smooth regions overlap with IoU 0.85 / 0.85
    (convex / concave) when measured, against 0.62 / 0.52 with each mesh's own scale x mean edge
    length; the filter reports the scale the radius amounts to on each mesh."""
    from meshlab_featreg import analysis
    from synthetic import decimated

    ms = load(registry_mesh("lion-head"))
    ms.current_mesh().compact()
    v, f = ms.current_mesh().vertex_matrix(), ms.current_mesh().face_matrix()
    v2, f2 = decimated(v, f, 0.5)
    radius = 2.5 * analysis.mean_edge_length(v, f)
    r1 = meshlab_featreg.extract((v, f), radius=radius)
    r2 = meshlab_featreg.extract((v2, f2), radius=radius)
    assert r1.stats["convex"]["weights"]["scale_used"] == pytest.approx(2.5)
    assert r2.stats["convex"]["weights"]["scale_used"] == pytest.approx(
        radius / analysis.mean_edge_length(v2, f2)
    )
    # a RichFloat holds a float
    assert r2.stats["convex"]["weights"]["radius"] == pytest.approx(radius, rel=1e-6)
    for kind in ("convex", "concave"):
        a, b = r1.regions[kind] >= 0, r2.regions[kind] >= 0
        assert analysis.transferred_iou(v, f, a, v2, f2, b) >= 0.75, kind


def test_a_very_noisy_scan_keeps_its_clean_regions():
    """bunny00 with noise of 0.3 mean edge lengths along the normals: with the defaults (which
    denoise it) its smooth regions overlap the clean mesh's with IoU 0.78 / 0.63 (convex /
    concave) when measured, and select 0.85 / 0.78 times the clean area; without denoising
    0.49 / 0.30."""
    from meshlab_featreg import analysis

    ms = load(registry_mesh("bunny00"))
    v, f = ms.current_mesh().vertex_matrix(), ms.current_mesh().face_matrix()
    area = analysis.vertex_areas(v, f)
    noisy = analysis.add_normal_noise(v, f, 0.3, seed=3)
    clean = meshlab_featreg.extract((v, f))
    denoised = meshlab_featreg.extract((noisy, f))
    plain = meshlab_featreg.extract((noisy, f), denoise_iterations=0)
    assert denoised.stats["convex"]["weights"]["denoise_iterations_used"] == 10
    assert clean.stats["convex"]["weights"]["denoise_iterations_used"] == 0

    def iou(r: meshlab_featreg.FeatureResult, kind: str) -> float:
        a, b = clean.regions[kind] >= 0, r.regions[kind] >= 0
        return float(area[a & b].sum() / area[a | b].sum())

    for kind in ("convex", "concave"):
        assert iou(denoised, kind) >= 0.6 and iou(denoised, kind) > iou(plain, kind) + 0.1, kind
        ratio = area[denoised.regions[kind] >= 0].sum() / area[clean.regions[kind] >= 0].sum()
        assert 0.67 < ratio < 1.5, kind


def test_inside_out_meshes_are_read_for_their_outside(mesh_file):
    """orientation (default outward): a closed mesh whose faces point inward, as scans often
    come, gets the weights, regions and curves of the outward mesh; as given (1), its kinds are
    swapped; the filter says which it did."""
    v, f = bumpy_sphere(6, subdivisions=4)
    _, convex, concave, r = weights(load(mesh_file(v, f)))
    _, in_convex, in_concave, r_in = weights(load(mesh_file(v, f[:, ::-1])))
    assert not r["turned"] and r["volume_ratio"] > 0.05 and r["cap_share"] == 0
    assert r_in["turned"] and r_in["volume_ratio"] == pytest.approx(-r["volume_ratio"])
    assert in_convex == pytest.approx(convex, abs=1e-9) and in_concave == pytest.approx(concave, abs=1e-9)
    _, given_convex, given_concave, r_given = weights(load(mesh_file(v, f[:, ::-1])), orientation=1)
    assert not r_given["turned"]
    assert given_convex == pytest.approx(concave, abs=1e-9)
    assert given_concave == pytest.approx(convex, abs=1e-9)
    out, inward = meshlab_featreg.extract((v, f)), meshlab_featreg.extract((v, f[:, ::-1]))
    assert out.counts()["convex"]["regions"] == 6
    for kind in ("convex", "concave"):
        assert np.array_equal(out.regions[kind] >= 0, inward.regions[kind] >= 0)
        assert len(out.curves[kind]) == len(inward.curves[kind])


def test_spikes_make_no_regions_of_their_own():
    """30 spikes of 3 e (single vertices pushed out or in along the normal, a scan's outliers) on
    a sphere with 6 bumps (10,242 vertices): with ignore_spikes (the default) stage 1 finds all 30
    and the regions are the clean mesh's (6 convex, none concave; IoU 0.99-1.00 in three seeds);
    measured as they are, the spikes made 7-12 convex and 6-12 concave regions of their own and
    the bumps' regions lost 40-45% of their overlap. Rotated, scaled and renumbered, the same
    spikes and regions."""
    v, f = bumpy_sphere(6, subdivisions=5)
    clean = meshlab_featreg.extract((v, f)).regions["convex"] >= 0
    w, _ = with_spikes(v, f, 30, 3.0)
    r = meshlab_featreg.extract((w, f))
    assert r.stats["convex"]["weights"]["spike_vertices"] == 30
    c = r.counts()
    assert (c["convex"]["regions"], c["concave"]["regions"]) == (6, 0)
    regions = r.regions["convex"] >= 0
    assert (regions & clean).sum() / (regions | clean).sum() >= 0.95
    as_is = meshlab_featreg.extract((w, f), ignore_spikes=False)
    assert as_is.stats["convex"]["weights"]["spike_vertices"] == 0
    assert as_is.counts()["convex"]["regions"] > 6
    # The mesh is not changed: the result's positions are the spiky ones.
    assert np.array_equal(r.vertices, w)
    # The same spikes and regions rotated, scaled and renumbered.
    rotation = np.linalg.qr(np.random.default_rng(4).standard_normal((3, 3)))[0]
    perm = np.random.default_rng(5).permutation(len(w))
    moved = meshlab_featreg.extract(((w @ rotation.T * 37.5 + 5.0)[perm], np.argsort(perm)[f]))
    assert moved.stats["convex"]["weights"]["spike_vertices"] == 30
    assert np.array_equal(moved.regions["convex"][np.argsort(perm)] >= 0, regions)


def test_holes_leave_the_features_around_them_as_they_were():
    """bunny00 with 20 holes of about 40 faces, as a raw scan has them where the scanner saw
    nothing: the holes' rims are borders, which have no hinge angle and cut the ball short, so
    that they bend no more than the surface did; the regions on the vertices left are the clean
    scan's (IoU 0.98-1.00 convex, 0.94-0.99 concave over three seeds, where a region ran through a
    hole), and no region hugs a rim."""
    ms = load(registry_mesh("bunny00"))
    v, f = ms.current_mesh().vertex_matrix(), ms.current_mesh().face_matrix()
    clean = meshlab_featreg.extract((v, f))
    w, g, kept = with_holes(v, f, 20)
    r = meshlab_featreg.extract((w, g))
    weights = r.stats["convex"]["weights"]
    assert weights["border_edges"] > 20 * 10 and weights["seam_vertices"] == 0
    rim = np.zeros(len(w), dtype=bool)
    edges = np.sort(np.concatenate([g[:, [0, 1]], g[:, [1, 2]], g[:, [2, 0]]]), axis=1)
    unique, uses = np.unique(edges, axis=0, return_counts=True)
    rim[unique[uses == 1].ravel()] = True
    for kind in ("convex", "concave"):
        a, b = clean.regions[kind][kept] >= 0, r.regions[kind] >= 0
        assert (a & b).sum() / (a | b).sum() >= 0.9, kind
        # the rims' share of the regions is at most what the clean regions had there
        assert (b & rim).sum() <= (a & rim).sum() + 10, kind


def test_floating_debris_does_not_change_the_features_of_the_scan():
    """bunny00 with 30 floating blobs of 12 vertices (icosahedra of one mean edge length, 1% of the
    vertices), as a raw scan's debris: the blobs bend more than any feature of the bunny, and they
    raised the 99th percentile of the unit, so that the bunny's concave regions lost half their
    vertices (865 against 1,617); left out of the unit (each under 1% of the vertices), the
    bunny's regions are the clean scan's, and stage 1 returns how many vertices and components it
    left out (its log names the MeshLab filter that removes them)."""
    ms = load(registry_mesh("bunny00"))
    v, f = ms.current_mesh().vertex_matrix(), ms.current_mesh().face_matrix()
    clean = meshlab_featreg.extract((v, f))
    w, g = with_blobs(v, f, 30)
    r = meshlab_featreg.extract((w, g))
    weights = r.stats["convex"]["weights"]
    assert (weights["small_components"], weights["unit_left_out_vertices"]) == (30, 360)
    # (within the change of the mean edge length, and so of the radius, that the blobs make)
    assert weights["scale"] == pytest.approx(clean.stats["convex"]["weights"]["scale"], rel=1e-3)
    for kind in ("convex", "concave"):
        a, b = clean.regions[kind] >= 0, r.regions[kind][: len(v)] >= 0
        assert (a & b).sum() / (a | b).sum() >= 0.99, kind
        assert len(r.curves[kind]) == len(clean.curves[kind]), kind
