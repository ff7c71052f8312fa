"""Stage 3 (smooth feature regions, Eq. 13-19) through the real plugin in pymeshlab: jagged
selections are smoothed and stay close, alpha = 0 keeps the raw region, the t-optimisation
reaches the exact box-constrained minimum, borders, holes, single vertices, whole and empty
selections, and invariance."""

from __future__ import annotations

import numpy as np
import pymeshlab
import pytest
from scipy.optimize import lsq_linear

from conftest import load, run_isolated
from synthetic import grid

STAGE3 = "compute_selection_smooth_feature_regions"


def disk_mesh(n: int = 60, radius: float = 28.0):
    """A flat disk-shaped mesh: the grid faces whose vertices lie within `radius` of the centre."""
    v, f = grid(n)
    c = n / 2
    keep = (np.hypot(v[f][:, :, 0] - c, v[f][:, :, 1] - c) <= radius).all(axis=1)
    used, inverse = np.unique(f[keep], return_inverse=True)
    return v[used], inverse.reshape(-1, 3).astype(np.int32)


def with_selection(v, f, selected) -> pymeshlab.MeshSet:
    """A MeshSet whose vertex selection is `selected` (through quality and MeshLab's own filter)."""
    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(v, f, v_scalar_array=selected.astype(float)))
    ms.compute_selection_by_condition_per_vertex(condselect="q > 0.5")
    assert (ms.current_mesh().vertex_selection_array() == selected).all()
    return ms


def smooth(ms: pymeshlab.MeshSet, **params):
    """Apply stage 3; return (selection, region ids, boundary polylines, returned values)."""
    source = ms.current_mesh_id()
    r = ms.apply_filter(STAGE3, **params)
    assert ms.current_mesh_id() == source  # the source mesh stays current
    m = ms.current_mesh()
    layer = ms.mesh(ms.mesh_number() - 1)
    return (
        m.vertex_selection_array().copy(),
        m.vertex_custom_scalar_attribute_array("featreg_smooth_region").astype(int),
        polylines(layer.vertex_matrix(), layer.edge_matrix()) if layer.edge_number() else [],
        r,
    )


def polylines(points: np.ndarray, edges: np.ndarray) -> list[tuple[np.ndarray, bool]]:
    """Split an edge mesh into its polylines: (points in order, closed)."""
    nxt = {int(a): int(b) for a, b in edges}
    has_pred = {int(b) for _, b in edges}
    out, seen = [], set()
    starts = [a for a in nxt if a not in has_pred] + list(nxt)
    for s in starts:
        if s in seen:
            continue
        chain = [s]
        seen.add(s)
        while chain[-1] in nxt and nxt[chain[-1]] not in seen:
            chain.append(nxt[chain[-1]])
            seen.add(chain[-1])
        closed = chain[-1] in nxt and nxt[chain[-1]] == s
        out.append((points[chain], closed))
    return out


def candidate_loops(f: np.ndarray, inside: np.ndarray):
    """The contour of `inside` (independently of the plugin): per loop, its (inside, outside)
    vertex pairs in order and whether it is closed. In each face with both kinds of vertices the
    contour goes from the outside->inside edge to the inside->outside edge."""
    succ, pred = {}, {}
    for tri in f:
        a = b = None
        for k in range(3):
            p, q = int(tri[k]), int(tri[(k + 1) % 3])
            if not inside[p] and inside[q]:
                a = (min(p, q), max(p, q))
            if inside[p] and not inside[q]:
                b = (min(p, q), max(p, q))
        if a and b:
            succ[a], pred[b] = b, a
    loops, seen = [], set()
    for e0 in list(succ) + list(pred):
        if e0 in seen:
            continue
        s = e0
        while s in pred and pred[s] != e0:
            s = pred[s]
        closed = s in pred
        chain = []
        e = s
        while e is not None and e not in seen:
            seen.add(e)
            chain.append(e if inside[e[0]] else (e[1], e[0]))  # (inside, outside)
            e = succ.get(e)
        loops.append((chain, closed))
    return loops


def turning(points: np.ndarray, closed: bool) -> float:
    """Sum of squared turning angles of a polyline (2D, in the plane z = 0)."""
    p = points[:, :2]
    if closed:
        a, b, c = np.roll(p, 1, axis=0), p, np.roll(p, -1, axis=0)
    else:
        a, b, c = p[:-2], p[1:-1], p[2:]
    u, w = b - a, c - b
    ang = np.arctan2(u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0], (u * w).sum(axis=1))
    return float((ang**2).sum())


def jagged_disc(v, centre, radius, seed, amplitude=0.6):
    """Vertices within radius + U(-amplitude, amplitude) edge lengths of the centre: a staircase
    boundary with one-vertex spikes and notches (more of them for larger amplitudes)."""
    rng = np.random.default_rng(seed)
    r = np.hypot(v[:, 0] - centre[0], v[:, 1] - centre[1])
    return r <= radius + rng.uniform(-amplitude, amplitude, len(v))


def mean_edge_length(v, f) -> float:
    e = np.unique(np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1), axis=0)
    return float(np.linalg.norm(v[e[:, 0]] - v[e[:, 1]], axis=1).mean())


@pytest.mark.parametrize(
    "seed, amplitude, factor", [(1, 0.6, 5.0), (2, 0.6, 5.0), (3, 0.6, 5.0), (1, 1.2, 3.0), (2, 1.2, 3.0)]
)
def test_jagged_disc_is_smoothed_and_stays_close(seed, amplitude, factor):
    """Default parameters (alpha = 0.2). The sliding of the points along their edges does most of
    the smoothing; boundary moves remove the spikes that pay for themselves."""
    v, f = disk_mesh()
    raw = jagged_disc(v, (30, 30), 15, seed, amplitude)
    sel, region, lines, r = smooth(with_selection(v, f, raw))
    # Raw boundary: the midpoint contour of the selection, its longest loop (the disc's outline;
    # the noise also makes specks and holes).
    loops = candidate_loops(f, raw)
    chain, closed = max(loops, key=lambda lc: len(lc[0]))
    midpoints = np.array([(v[a] + v[b]) / 2 for a, b in chain])
    before = turning(midpoints, closed)
    pts, closed_after = max(lines, key=lambda pc: len(pc[0]))
    after = turning(pts, closed_after)
    area = np.zeros(len(v))
    tri = np.linalg.norm(np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]), axis=1) / 6
    np.add.at(area, f.ravel(), np.repeat(tri, 3))
    symdiff = area[sel != raw].sum() / area[raw].sum()
    print(
        f"seed {seed}, noise {amplitude}: squared turning angles {before:.1f} -> {after:.1f} "
        f"({before / after:.1f}x), symmetric difference {100 * symdiff:.2f}% of the region's area, "
        f"{r['removed']} removed, {r['added']} added"
    )
    assert before / after >= factor
    assert symdiff < 0.05
    assert r["energy_after"] <= r["energy_before"] and r["converged"]
    assert r["loops"] == len(lines) == len(candidate_loops(f, sel))


def test_larger_alpha_moves_boundary_vertices():
    v, f = disk_mesh()
    raw = jagged_disc(v, (30, 30), 15, 1, 1.2)
    _, _, _, r = smooth(with_selection(v, f, raw), alpha=0.5)
    assert r["removed"] + r["added"] > 0 and r["energy_after"] < r["energy_before"]


def test_alpha_zero_keeps_the_raw_region_and_raising_alpha_never_raises_I():
    v, f = disk_mesh()
    raw = jagged_disc(v, (30, 30), 15, 4)
    sel, _, _, r = smooth(with_selection(v, f, raw), alpha=0.0)
    assert (sel == raw).all() and r["removed"] == r["added"] == 0
    previous = r["internal_after"]
    for alpha in (0.1, 0.2, 0.3, 0.5, 0.7):
        _, _, _, r = smooth(with_selection(v, f, raw), alpha=alpha)
        assert r["internal_after"] <= previous * (1 + 1e-9), alpha
        previous = r["internal_after"]


def test_t_optimisation_reaches_the_exact_box_constrained_minimum():
    """With alpha = 0 the result is the raw region's contour with the t's minimising I(C): compare
    with scipy's bounded least squares (BVLS) on the same energy."""
    v, f = grid(14)
    x, y = v[:, 0], v[:, 1]
    raw = (np.hypot(x - 4, y - 4) <= 2.6) | (np.hypot(x - 10, y - 9) <= 2.2) | ((x == 11) & (y == 3))
    _, _, lines, r = smooth(with_selection(v, f, raw), alpha=0.0)
    L = mean_edge_length(v, f)
    expected = 0.0
    for chain, closed in candidate_loops(f, raw):
        n = len(chain)
        o = np.array([v[b] for _, b in chain]) / L
        d = np.array([v[a] - v[b] for a, b in chain]) / L
        rows, rhs = [], []
        terms = [((i, 1.0), ((i + 1) % n, -1.0)) for i in range(n if closed else n - 1)]
        terms += [
            (((i - 1) % n, 1.0), (i, -2.0), ((i + 1) % n, 1.0))
            for i in (range(n) if closed else range(1, n - 1))
        ]
        for term in terms:
            for axis in range(3):
                row = np.zeros(n)
                c = 0.0
                for i, w in term:
                    row[i] += w * d[i, axis]
                    c += w * o[i, axis]
                rows.append(row)
                rhs.append(-c)
        A, b = np.array(rows), np.array(rhs)
        sol = lsq_linear(A, b, bounds=(0, 1), method="bvls", tol=1e-14)
        expected += float(((A @ sol.x - b) ** 2).sum())
    assert r["loops"] == 3
    assert r["internal_after"] == pytest.approx(expected, rel=1e-6)
    assert r["internal_before"] == pytest.approx(expected, rel=1e-6)


def test_region_touching_the_border_gives_an_open_chain():
    v, f = grid(20)
    raw = np.hypot(v[:, 0], v[:, 1] - 10) <= 6  # a half disc on the left border
    sel, _, lines, r = smooth(with_selection(v, f, raw))
    assert r["loops"] == 1 and len(lines) == 1 and not lines[0][1]
    ends = lines[0][0][[0, -1]]
    assert np.allclose(ends[:, 0], 0)  # the chain ends on the mesh border x = 0


def test_region_with_a_hole_has_two_loops():
    v, f = grid(30)
    r_ = np.hypot(v[:, 0] - 15, v[:, 1] - 15)
    raw = (r_ >= 4) & (r_ <= 10)
    sel, region, lines, r = smooth(with_selection(v, f, raw))
    assert r["regions"] == 1 and r["loops"] == 2 and all(closed for _, closed in lines)
    assert not sel[r_ < 3].any()  # the hole stays a hole
    assert set(region[sel]) == {0}


def test_one_vertex_region_stays_one_region():
    v, f = grid(10)
    raw = np.zeros(len(v), bool)
    raw[5 * 11 + 5] = True
    sel, region, lines, r = smooth(with_selection(v, f, raw))
    assert r["regions"] == 1 and r["loops"] == 1 and lines[0][1]
    assert sel.sum() >= 1 and region[sel].tolist() == [0] * sel.sum()


def test_whole_mesh_selected_has_nothing_to_smooth():
    v, f = grid(8)
    raw = np.ones(len(v), bool)
    sel, _, lines, r = smooth(with_selection(v, f, raw))
    assert sel.all() and r["loops"] == 0 and lines == []


def test_same_result_after_scaling_rotation_and_reordering():
    # A jittered disk: a regular grid has exact ties between moves, which any sequential greedy
    # process breaks by vertex order; real meshes do not.
    v, f = disk_mesh(40, 19)
    v = v + np.column_stack([np.random.default_rng(9).uniform(-0.2, 0.2, (len(v), 2)), np.zeros(len(v))])
    raw = jagged_disc(v, (20, 20), 10, 5)
    ref = smooth(with_selection(v, f, raw))[0]
    rot, _ = np.linalg.qr(np.random.default_rng(1).normal(size=(3, 3)))
    rot *= np.sign(np.linalg.det(rot))
    for transformed in (v * 1000.0, v * 1e-3 @ rot.T + 3.0):
        assert (smooth(with_selection(transformed, f, raw))[0] == ref).all()
    perm = np.random.default_rng(2).permutation(len(v))
    v2 = np.empty_like(v)
    v2[perm] = v
    raw2 = np.empty_like(raw)
    raw2[perm] = raw
    assert (smooth(with_selection(v2, perm[f], raw2))[0][perm] == ref).all()


def test_empty_selection_says_what_to_do(mesh_file):
    v, f = grid(6)
    run = run_isolated(mesh_file(v, f), STAGE3)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.error and "No vertex is selected" in run.error


@pytest.mark.parametrize(
    "params, expected",
    [
        (dict(alpha=-0.1), "alpha must be in [0, 1]"),
        (dict(alpha=1.5), "alpha must be in [0, 1]"),
        (dict(max_rounds=-1), "max_rounds: the round cap"),
        (dict(window=65), "window"),
    ],
)
def test_bad_parameters(mesh_file, params, expected):
    v, f = grid(6)
    run = run_isolated(mesh_file(v, f), STAGE3, before=[("set_selection_all", {})], **params)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.error_type == "PyMeshLabException" and expected in run.error, run.error


def test_bad_meshes_give_clear_errors(mesh_file):
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    f = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3], [0, 1, 2]])  # non-manifold
    run = run_isolated(mesh_file(v, f), STAGE3, before=[("set_selection_all", {})])
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.error and "non-manifold" in run.error
    run = run_isolated(mesh_file(v, None), STAGE3, before=[("set_selection_all", {})])
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.error and "no faces" in run.error


def test_real_mesh_after_stage2(tmp_path):
    from conftest import registry_mesh

    ms = load(registry_mesh("lion-head"))
    ms.compute_scalar_feature_weights_by_hinge_angle(feature_kind=0)
    r2 = ms.compute_selection_raw_feature_regions()
    raw = ms.current_mesh().vertex_selection_array().copy()
    sel, region, lines, r = smooth(ms)
    assert r["regions"] == r2["regions"] and r["energy_after"] < r["energy_before"]
    assert (sel != raw).mean() < 0.05 and set(np.unique(region[sel])) == set(range(r["regions"]))


def test_selected_vertices_on_no_face_are_ignored_by_stages_3_and_4():
    """Two selected points that belong to no face are no region (stage 3) and no curve (stage 4),
    and the log says how many were ignored."""
    v, f = grid(30, 30)
    region = (np.abs(v[:, 1] - 15) <= 1) & (v[:, 0] >= 5) & (v[:, 0] <= 25)  # a band 3 x 21

    def run(extra_points: int) -> tuple[dict, dict]:
        vv = np.vstack([v, np.array([[100.0 + i, 100.0, 0.0] for i in range(extra_points)]).reshape(-1, 3)])
        ms = pymeshlab.MeshSet()
        ms.add_mesh(pymeshlab.Mesh(vv, f, v_scalar_array=np.ones(len(vv))))
        sel = np.concatenate([region, np.ones(extra_points, dtype=bool)]).astype(float)
        ms.current_mesh().add_vertex_custom_scalar_attribute(sel, "test_selection")
        ms.compute_selection_by_condition_per_vertex(condselect="test_selection > 0.5")
        s = ms.apply_filter("compute_selection_smooth_feature_regions")
        ms.set_current_mesh(0)
        c = ms.apply_filter("generate_feature_curves_by_skeleton")
        return s, c

    s0, c0 = run(0)
    s2, c2 = run(2)
    assert s0["regions"] == 1 and s2["regions"] == 1
    assert c0["curves"] == c2["curves"] >= 1
