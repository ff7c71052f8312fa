"""Stage 4 (feature curves, Eq. 20) through the real plugin in pymeshlab: a ridge gives one curve
on its crest, a Y three branches at one junction, a box's edges 12 curves at 8 junctions, an
annulus a loop, spur pruning, invariance, and bad input."""

from __future__ import annotations

import numpy as np
import pymeshlab
import pytest

from conftest import run_isolated
from synthetic import cube, grid

STAGE1 = "compute_scalar_feature_weights_by_hinge_angle"
STAGE4 = "generate_feature_curves_by_skeleton"


def with_selection_and_quality(v, f, selected, quality) -> pymeshlab.MeshSet:
    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(v, f, v_scalar_array=np.asarray(quality, float)))
    m = ms.current_mesh()
    m.add_vertex_custom_scalar_attribute(np.asarray(selected, float), "test_selection")
    ms.compute_selection_by_condition_per_vertex(condselect="test_selection > 0.5")
    assert (ms.current_mesh().vertex_selection_array() == selected).all()
    return ms


def curves(ms: pymeshlab.MeshSet, **params):
    """Apply stage 4; return (skeleton selection, curve ids, polylines [(points, closed)], result)."""
    source = ms.current_mesh_id()
    r = ms.apply_filter(STAGE4, **params)
    assert ms.current_mesh_id() == source
    m = ms.current_mesh()
    layer = ms.mesh(ms.mesh_number() - 1)
    pts = layer.vertex_matrix()
    ids = layer.vertex_scalar_array().astype(int)
    edges = layer.edge_matrix() if layer.edge_number() else np.zeros((0, 2), int)
    lines = []
    for c in range(r["curves"]):
        idx = np.flatnonzero(ids == c)
        inner = {(int(a), int(b)) for a, b in edges if ids[a] == c}
        closed = len(idx) > 2 and len(inner) == len(idx)
        lines.append((pts[idx], closed))
    return (
        m.vertex_selection_array().copy(),
        m.vertex_custom_scalar_attribute_array("featreg_curve").astype(int),
        lines,
        r,
    )


def length(points: np.ndarray, closed: bool) -> float:
    seg = np.diff(np.vstack([points, points[:1]]) if closed else points, axis=0)
    return float(np.linalg.norm(seg, axis=1).sum())


def test_ridge_gives_one_curve_on_its_crest():
    n = 40
    v, f = grid(n, 20)
    y0 = 10.0
    v[:, 2] = 3.0 * np.maximum(0, 1 - np.abs(v[:, 1] - y0) / 6)  # a tent along x at y = 10
    crest = 1 - np.abs(v[:, 1] - y0) / 6
    strip = (np.abs(v[:, 1] - y0) <= 2.5) & (v[:, 0] >= 3) & (v[:, 0] <= n - 3)
    _, _, lines, r = curves(with_selection_and_quality(v, f, strip, crest))
    assert r["curves"] == 1 and r["junctions"] == 0
    pts, closed = lines[0]
    assert not closed
    # Every point within half a mean edge length of the crest line y = 10, z = 3.
    L = 1.138  # mean edge length of this grid (unit squares and their diagonals)
    dist = np.hypot(pts[:, 1] - y0, pts[:, 2] - 3.0)
    assert dist.max() <= 0.5 * L, dist.max()
    assert pts[:, 0].min() <= 5 and pts[:, 0].max() >= n - 5  # along the whole strip


def test_band_curves_run_on_to_the_ends_of_their_regions():
    # A tent's crest band whose weights fade towards its two ends (as at a crease's ends): the
    # skeleton stops short of the band's tips, extend_curve_ends carries the curve on to them.
    n = 40
    v, f = grid(n, 20)
    y0 = 10.0
    v[:, 2] = 3.0 * np.maximum(0, 1 - np.abs(v[:, 1] - y0) / 6)
    fade = np.clip(np.minimum(v[:, 0] - 3, n - 3 - v[:, 0]) / 8, 0, 1)
    crest = (1 - np.abs(v[:, 1] - y0) / 6) * fade
    strip = (np.abs(v[:, 1] - y0) <= 2.5) & (v[:, 0] >= 3) & (v[:, 0] <= n - 3)
    spans = {}
    for extend in (False, True):
        _, _, lines, r = curves(with_selection_and_quality(v, f, strip, crest), extend_curve_ends=extend)
        assert r["curves"] == 1
        pts = lines[0][0]
        assert np.abs(pts[:, 1] - y0).max() <= 0.6  # on the crest
        spans[extend] = (pts[:, 0].min(), pts[:, 0].max())
    assert spans[True][0] <= spans[False][0] - 1 and spans[True][1] >= spans[False][1] + 1, spans
    assert spans[True][0] <= 5 and spans[True][1] >= n - 5, spans


def test_y_shaped_region_gives_three_branches_at_one_junction():
    v, f = grid(60, 60)
    x, y = v[:, 0] - 30, v[:, 1] - 30
    region = np.zeros(len(v), bool)
    for angle in (90, 210, 330):
        d = np.array([np.cos(np.radians(angle)), np.sin(np.radians(angle))])
        t = x * d[0] + y * d[1]
        off = np.abs(-x * d[1] + y * d[0])
        region |= (t >= 0) & (t <= 22) & (off <= 1.6)
    region |= np.hypot(x, y) <= 2
    quality = np.ones(len(v))
    _, _, lines, r = curves(with_selection_and_quality(v, f, region, quality))
    assert r["curves"] == 3 and r["junctions"] == 1
    assert all(length(p, c) > 15 for p, c in lines)


def test_box_edges_give_12_curves_at_8_junctions():
    n = 10
    v, f = cube(n)
    on_edge = ((v <= 1) | (v >= n - 1)).sum(axis=1) >= 2  # within one edge length of a box edge
    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(v, f))
    ms.apply_filter(STAGE1, feature_kind=0)
    m = ms.current_mesh()
    m.add_vertex_custom_scalar_attribute(on_edge.astype(float), "test_selection")
    ms.compute_selection_by_condition_per_vertex(condselect="test_selection > 0.5")
    _, _, lines, r = curves(ms)
    assert r["curves"] == 12 and r["junctions"] == 8, r
    assert r["regions"] == 1 and r["feature_kind"] == 0


def test_annulus_gives_one_closed_loop():
    v, f = grid(40, 40)
    rr = np.hypot(v[:, 0] - 20, v[:, 1] - 20)
    region = (rr >= 8) & (rr <= 11)
    _, _, lines, r = curves(with_selection_and_quality(v, f, region, np.ones(len(v))))
    assert r["curves"] == 1 and r["junctions"] == 0 and lines[0][1]
    radius = np.hypot(lines[0][0][:, 0] - 20, lines[0][0][:, 1] - 20)
    assert 8 <= radius.min() and radius.max() <= 11


@pytest.mark.parametrize("min_spur, n_curves, n_junctions", [(0.0, 5, 2), (6.0, 3, 1), (30.0, 1, 0)])
def test_spur_pruning_removes_short_branches_only(min_spur, n_curves, n_junctions):
    """A long strip with a short side branch (about 4 edge lengths) and a long one (about 12):
    with no pruning, the strip in three pieces and the two branches at two junctions; pruning the
    short branch merges two pieces; pruning both leaves the strip alone."""
    v, f = grid(60, 40)
    x, y = v[:, 0], v[:, 1]
    region = (np.abs(y - 10) <= 1) & (x >= 5) & (x <= 55)
    region |= (np.abs(x - 20) <= 1) & (y >= 10) & (y <= 15)  # short branch
    region |= (np.abs(x - 40) <= 1) & (y >= 10) & (y <= 23)  # long branch
    _, _, lines, r = curves(
        with_selection_and_quality(v, f, region, np.ones(len(v))),
        min_spur_length=min_spur,
        min_curve_length=0.0,
        min_curve_aspect=0.0,
    )  # what is left after pruning is judged by the spur rule only (no twig, no aspect rule)
    assert (r["curves"], r["junctions"]) == (n_curves, n_junctions), r
    assert len(lines) == r["curves"]


def test_same_curves_after_scaling_rotation_and_reordering():
    v, f = grid(40, 30)
    v = v + np.column_stack([np.random.default_rng(3).uniform(-0.15, 0.15, (len(v), 2)), np.zeros(len(v))])
    rr = np.hypot(v[:, 0] - 20, v[:, 1] - 15)
    region = (np.abs(v[:, 1] - 15) <= 1.6) & (v[:, 0] >= 4) & (v[:, 0] <= 36) | (rr <= 4)
    quality = np.exp(-((v[:, 1] - 15) ** 2) / 4)
    ref_sel, _, ref_lines, ref = curves(with_selection_and_quality(v, f, region, quality))
    rot, _ = np.linalg.qr(np.random.default_rng(1).normal(size=(3, 3)))
    rot *= np.sign(np.linalg.det(rot))
    for scale, R in ((1000.0, np.eye(3)), (1e-3, rot)):
        sel, _, lines, r = curves(with_selection_and_quality(v * scale @ R.T, f, region, quality))
        assert (sel == ref_sel).all() and r["curves"] == ref["curves"]
        assert r["total_length"] == pytest.approx(ref["total_length"] * scale, rel=1e-6)
    perm = np.random.default_rng(2).permutation(len(v))
    v2 = np.empty_like(v)
    v2[perm] = v
    reg2, q2 = np.empty_like(region), np.empty_like(quality)
    reg2[perm], q2[perm] = region, quality
    sel, _, _, r = curves(with_selection_and_quality(v2, perm[f], reg2, q2))
    assert (sel[perm] == ref_sel).all() and r["total_length"] == pytest.approx(ref["total_length"], rel=1e-6)


def test_points_lie_on_the_surface_and_skeleton_is_selected():
    v, f = grid(30, 30)
    v[:, 2] = 0.3 * np.sin(v[:, 0] / 4) * np.cos(v[:, 1] / 5)
    region = np.hypot(v[:, 0] - 15, v[:, 1] - 15) <= 7
    # A disc's skeleton is short: keep it (min_curve_length 0) to look at its points.
    sel, curve_id, lines, r = curves(
        with_selection_and_quality(v, f, region, np.ones(len(v))), min_curve_length=0.0, min_curve_aspect=0.0
    )
    assert sel.any() and (sel <= region).all() and (curve_id[sel] >= 0).all() and (curve_id[~sel] == -1).all()
    # Each point lies on the surface: the height function's value there, within the mesh's own
    # piecewise-linear approximation (0.05 is far below the 0.3 amplitude).
    for pts, _ in lines:
        expected = 0.3 * np.sin(pts[:, 0] / 4) * np.cos(pts[:, 1] / 5)
        assert np.abs(pts[:, 2] - expected).max() < 0.05


def test_no_selection_and_no_quality_give_clear_errors(mesh_file):
    v, f = grid(8)
    run = run_isolated(mesh_file(v, f), STAGE4)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.error and "no vertex quality" in run.error
    run = run_isolated(mesh_file(v, f, quality=np.linspace(0, 1, len(v))), STAGE4)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.error and "No vertex is selected" in run.error


@pytest.mark.parametrize(
    "params, expected",
    [
        (dict(omega=1.5), "omega"),
        (dict(min_spur_length=-1.0), "spur"),
        (dict(smoothing_iterations=-1), "smoothing"),
    ],
)
def test_bad_parameters(mesh_file, params, expected):
    v, f = grid(8)
    run = run_isolated(
        mesh_file(v, f, quality=np.linspace(0, 1, len(v))),
        STAGE4,
        before=[("set_selection_all", {})],
        **params,
    )
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.error_type == "PyMeshLabException" and expected in run.error.lower(), run.error


def test_kind_comes_from_stage1_ridges_red_ravines_blue():
    from synthetic import l_prism

    v, f = l_prism(6)
    near_reflex = np.hypot(v[:, 0] - 6, v[:, 1] - 6) <= 1.01  # the reflex vertical edge x = y = 6
    for kind, colour_axis, name in ((1, 2, "ravines"), (0, 0, "ridges")):
        ms = pymeshlab.MeshSet()
        ms.add_mesh(pymeshlab.Mesh(v, f), "prism")
        ms.apply_filter(STAGE1, feature_kind=kind)
        m = ms.current_mesh()
        m.add_vertex_custom_scalar_attribute(near_reflex.astype(float), "test_selection")
        ms.compute_selection_by_condition_per_vertex(condselect="test_selection > 0.5")
        # a short band: keep its curve
        _, _, lines, r = curves(ms, min_curve_aspect=0.0, min_curve_length=0.0)
        layer = ms.mesh(ms.mesh_number() - 1)
        rgba = layer.vertex_color_matrix()
        assert r["feature_kind"] == kind and r["curves"] >= 1
        assert (rgba[:, colour_axis] > 0.6).all() and name in ms.mesh(ms.mesh_number() - 1).label()
