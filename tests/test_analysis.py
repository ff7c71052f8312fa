"""meshlab_featreg.analysis on meshes with known answers: edges and their lengths, vertex areas,
creases (signed and sharp), sampling and distances of segments, precision and recall, turning
angles of polylines, the parts and midpoint refinement of a mesh, noise and the transferred
overlap of regions."""

from __future__ import annotations

import numpy as np
import pytest

from meshlab_featreg import analysis
from synthetic import cube, faceted_cylinder, grid, l_prism


def triangle_areas(v: np.ndarray, f: np.ndarray) -> np.ndarray:
    return 0.5 * np.linalg.norm(np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]), axis=1)


def test_edges_lengths_and_vertex_areas_of_a_grid():
    v, f = grid(2)  # 9 vertices, 8 triangles; the diagonals from (i, j) to (i + 1, j + 1)
    assert analysis.face_edges(f).shape == (8, 3, 2)
    e = analysis.unique_edges(f)
    assert len(e) == 16 and np.all(e[:, 0] < e[:, 1])
    assert [tuple(x) for x in e] == sorted(tuple(x) for x in e)
    lengths = np.sort(analysis.edge_lengths(v, f))
    assert np.allclose(lengths, [1.0] * 12 + [np.sqrt(2.0)] * 4)
    assert analysis.mean_edge_length(v, f) == pytest.approx((12 + 4 * np.sqrt(2.0)) / 16)
    areas = analysis.vertex_areas(v, f)
    assert areas.sum() == pytest.approx(4.0) and areas[4] == pytest.approx(1.0)  # the centre: 6 halves / 3
    assert areas[0] == pytest.approx(1.0 / 3.0) and areas[2] == pytest.approx(1.0 / 6.0)


def test_sharp_creases_of_a_cube_and_an_l_prism_whatever_the_orientation():
    v, f = cube(2)  # 12 cube edges of 2 mesh edges each, at 90 degrees; the diagonals are flat
    c = analysis.sharp_creases(v, f)
    assert len(c.edges) == 24 and np.all(c.convex) and c.inconsistent == 0
    assert np.allclose(c.degrees, 90.0)
    assert c.segments(v).shape == (24, 2, 3)
    assert len(analysis.crease_segments(v, f, 45.0)["convex"]) == 24  # the signed angles agree
    inward = analysis.sharp_creases(v, f[:, ::-1])  # the whole mesh turned inside out
    assert np.array_equal(inward.edges, c.edges) and np.all(inward.convex)
    flipped = f.copy()
    flipped[0] = flipped[0, ::-1]  # one face against its neighbours: its 3 edges are not creases
    one = analysis.sharp_creases(v, flipped)
    assert one.inconsistent == 3 and len(one.edges) <= 24
    v, f = l_prism(1)  # one reflex vertical edge at x = y = 1
    c = analysis.sharp_creases(v, f)
    concave = c.segments(v)[~c.convex]
    assert len(concave) == 1 and np.allclose(concave[0][:, :2], 1.0)
    assert np.allclose(c.degrees, 90.0) and analysis.sharp_creases(v, f, 95.0).edges.shape == (0, 2)


def test_hinge_angles_and_crease_segments_of_an_l_prism():
    v, f = l_prism(1)
    e, angle = analysis.hinge_angles(v, f)
    assert np.all(np.isclose(np.abs(angle), np.pi / 2) | np.isclose(angle, 0.0, atol=1e-12))
    creases = analysis.crease_segments(v, f, 45.0)
    assert len(creases["concave"]) == 1 and np.allclose(creases["concave"][0][:, :2], 1.0)


def test_a_crease_of_exactly_the_limit_in_single_precision_counts():
    # two unit squares folded by 45 degrees along an edge, moved off the origin and written in
    # float32, as a model's file holds them
    c, s = np.cos(np.radians(45.0)), np.sin(np.radians(45.0))
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [1, -c, -s], [0, -c, -s]]) + [0.1, 0.3, 0.7]
    v = v.astype(np.float32).astype(float)
    f = np.array([[0, 1, 2], [0, 2, 3], [1, 0, 5], [1, 5, 4]])
    _, angle = analysis.hinge_angles(v, f)
    assert 44.9999 < np.degrees(np.abs(angle)).max() < 45.0  # rounding moved it below the limit
    creases = analysis.crease_segments(v, f, 45.0)
    assert len(creases["convex"]) + len(creases["concave"]) == 1
    assert len(analysis.crease_segments(v, f, 45.01)["convex"]) == 0


def test_sample_segments_middles_and_ends():
    seg = np.array([[[0.0, 0, 0], [1.0, 0, 0]]])
    points, weights = analysis.sample_segments(seg, 0.25)
    assert np.allclose(points[:, 0], [0.125, 0.375, 0.625, 0.875]) and np.allclose(weights, 0.25)
    points, weights = analysis.sample_segments(seg, 0.25, ends=True)
    assert np.allclose(points[:, 0], [0.0, 0.25, 0.5, 0.75, 1.0]) and np.allclose(weights, 0.25)
    points, weights = analysis.sample_segments(np.zeros((0, 2, 3)), 0.1)
    assert points.shape == (0, 3) and weights.shape == (0,)


def test_segment_distances_between_parallel_segments():
    p = np.array([[[0.0, 0, 0], [1.0, 0, 0]]])
    q = np.array([[[0.0, 0.5, 0], [1.0, 0.5, 0]]])
    d = analysis.segment_distances(p, q, unit=0.5)  # in units of 0.5: the distance is 1
    assert d.length == pytest.approx(2.0) and d.mean() == pytest.approx(1.0, abs=1e-3)
    assert d.near(1.01) == pytest.approx(100.0) and d.near(0.9) == 0.0
    nothing = analysis.segment_distances(p, np.zeros((0, 2, 3)), unit=1.0)
    assert np.all(np.isinf(nothing.distance)) and nothing.near(10.0) == 0.0
    empty = analysis.segment_distances(np.zeros((0, 2, 3)), q, unit=1.0)
    assert np.isnan(empty.near(1.0)) and np.isnan(empty.mean()) and empty.length == 0.0


def test_precision_recall_and_offset_of_curves_on_the_creases():
    v, f = cube(2)
    creases = analysis.crease_segments(v, f, 45.0)["convex"]
    on = [np.vstack(s) for s in creases]  # every crease edge as a curve
    assert analysis.precision_recall(on, creases, 0.01, 0.05) == pytest.approx((1.0, 1.0))
    beside = [p + [0.0, 0.0, 5.0] for p in on]
    assert analysis.precision_recall(beside, creases, 0.5, 0.05) == (0.0, 0.0)
    assert analysis.precision_recall([], creases, 0.1, 0.05) == (1.0, 0.0)
    # the curves' samples lie between those of the creases, a quarter as far apart
    assert analysis.median_offset(on, creases, 0.05) <= 0.05 / 8 + 1e-12
    assert analysis.polyline_segments([np.zeros((1, 3))]).shape == (0, 2, 3)


def test_squared_turning_angles_of_polygons_and_chains():
    for n in (3, 4, 12):
        a = 2 * np.pi * np.arange(n) / n
        polygon = np.column_stack([np.cos(a), np.sin(a), np.zeros(n)])
        expected = n * (2 * np.pi / n) ** 2
        assert analysis.squared_turning_angles([(polygon, True)]) == pytest.approx(expected)
        repeated = np.vstack([polygon[:1], polygon, polygon[:1]])  # repeated points merged
        assert analysis.squared_turning_angles([(repeated, True)]) == pytest.approx(expected)
    corner = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0]])
    assert analysis.squared_turning_angles([(corner, False)]) == pytest.approx((np.pi / 2) ** 2)
    line = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]])
    both = [(line, False), (corner, False), (corner[:2], False)]
    assert analysis.squared_turning_angles(both) == pytest.approx((np.pi / 2) ** 2)


def test_parts_of_a_mesh_and_midpoint_subdivision():
    v, f = cube(1)
    top = analysis.faces_above(v, f, axis=2, fraction=0.1)
    assert np.count_nonzero(top) == 2 and np.all(v[f[top]][..., 2] == 1.0)
    sv, sf, index = analysis.submesh(v, f, top)
    assert len(sv) == 4 and np.array_equal(index[sf], f[top]) and np.array_equal(sv, v[index])
    assert len(analysis.submesh(v, f)[0]) == len(v)
    v, f = grid(1)  # two triangles
    mask = np.array([True, True, False, False])
    v4, f4, (m4,) = analysis.subdivide_midpoints(v, f, [mask])
    assert len(v4) == 4 + 5 and len(f4) == 8
    assert triangle_areas(v4, f4).sum() == pytest.approx(1.0) and np.all(triangle_areas(v4, f4) > 0)
    assert np.array_equal(v4[:4], v) and np.count_nonzero(m4) == 3  # the midpoint of 0-1 as well
    assert np.allclose(v4[m4][2], [0.5, 0.0, 0.0])


def test_normal_noise_and_transferred_iou():
    v, f = cube(3)
    assert np.array_equal(analysis.add_normal_noise(v, f, 0.0), v)
    noisy = analysis.add_normal_noise(v, f, 0.1, seed=4)
    assert np.array_equal(noisy, analysis.add_normal_noise(v, f, 0.1, seed=4))
    step = np.einsum("ij,ij->i", noisy - v, analysis.vertex_normals(v, f))
    assert np.allclose(np.linalg.norm(noisy - v, axis=1), np.abs(step))  # along the normals
    inside = v[:, 2] > 1.5
    assert analysis.transferred_iou(v, f, inside, v, f, inside) == pytest.approx(1.0)
    assert analysis.transferred_iou(v, f, inside, v, f, ~inside) == pytest.approx(0.0)


def _face_set(v: np.ndarray, f: np.ndarray) -> set[tuple]:
    """The faces as cyclically rotated tuples of their corners' positions (orientation kept)."""
    out = set()
    for face in f:
        corners = [tuple(v[i]) for i in face]
        k = corners.index(min(corners))
        out.add(tuple(corners[k:] + corners[:k]))
    return out


def fan_disk(sides: int = 24) -> tuple[np.ndarray, np.ndarray]:
    """A unit disk as a fan of isosceles triangles around its centre."""
    t = 2 * np.pi * np.arange(sides) / sides
    v = np.vstack([[0.0, 0.0, 0.0], np.column_stack([np.cos(t), np.sin(t), np.zeros(sides)])])
    i = np.arange(sides)
    return v, np.column_stack([np.zeros(sides, dtype=int), 1 + i, 1 + (i + 1) % sides])


@pytest.mark.parametrize(
    "mesh, limit",
    # faceted_cylinder: every pattern of splits; fan_disk with its legs alone split: every
    # triangle a tie of two equally long diagonals
    [(faceted_cylinder(12), 0.3), (fan_disk(24), 0.5)],
)
def test_split_long_edges_keeps_the_surface_and_depends_on_the_geometry_only(mesh, limit):
    v, f = mesh
    sv, sf = analysis.split_long_edges(v, f, limit)
    assert np.array_equal(sv[: len(v)], v)  # the mesh's own vertices first
    assert analysis.edge_lengths(sv, sf).max() <= limit
    area = lambda a, b: (
        0.5 * np.linalg.norm(np.cross(a[b[:, 1]] - a[b[:, 0]], a[b[:, 2]] - a[b[:, 0]]), axis=1)
    )
    assert area(sv, sf).sum() == pytest.approx(area(v, f).sum(), rel=1e-12)

    # The faces keep their orientation: the same enclosed volume (the disk's is 0, its normals +z).
    def volume(a: np.ndarray, b: np.ndarray) -> float:
        return (
            float(
                np.einsum("ij,ij->", a[b[:, 0]], np.cross(a[b[:, 1]] - a[b[:, 0]], a[b[:, 2]] - a[b[:, 0]]))
            )
            / 6
        )

    assert volume(sv, sf) == pytest.approx(volume(v, f), rel=1e-12, abs=1e-12)
    if np.ptp(v[:, 2]) == 0:
        assert np.allclose(analysis.face_normals(sv, sf), [0, 0, 1])
    # The same faces, whatever the numbering of the vertices and faces and the orientation.
    rng = np.random.default_rng(4)
    perm = rng.permutation(len(v))
    pv, pf = v[np.argsort(perm)], perm[f][rng.permutation(len(f))]
    assert _face_set(*analysis.split_long_edges(pv, pf, limit)) == _face_set(sv, sf)
    turned = analysis.split_long_edges(v, f[:, ::-1], limit)
    assert _face_set(turned[0], turned[1][:, ::-1]) == _face_set(sv, sf)
    # Nothing to split: the mesh itself.
    same = analysis.split_long_edges(v, f, 10.0)
    assert np.array_equal(same[0], v) and np.array_equal(same[1], f)


def test_unique_pairs_is_numpy_unique_of_the_rows():
    rng = np.random.default_rng(4)
    for n in (0, 1, 7, 5000):
        pairs = np.sort(rng.integers(0, 60, (n, 2)), axis=1)
        unique, inverse = analysis.unique_pairs(pairs)
        expected, expected_inverse = np.unique(pairs.reshape(-1, 2), axis=0, return_inverse=True)
        assert np.array_equal(unique, expected.reshape(-1, 2))
        assert np.array_equal(inverse, expected_inverse.reshape(-1))
        assert np.array_equal(unique[inverse], pairs.reshape(-1, 2))
