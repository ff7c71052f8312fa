"""meshlab_featreg.contours on grids with known answers: the midpoint contour of a vertex set,
joining segments into chains, cutting polylines to a part, matching boundary points to edges, and
the mesh cut along a contour (areas kept, colours ending on the contour)."""

from __future__ import annotations

import numpy as np
import pytest

from meshlab_featreg.contours import (
    EdgeContour,
    chain_segments,
    contour_on_edges,
    cut_along,
    kept_runs,
    midpoint_contour,
)
from meshlab_featreg.layers import Boundary
from synthetic import grid

CENTRE = 12  # vertex (2, 2) of a 4 x 4 grid: six triangles around it


def triangle_areas(v: np.ndarray, f: np.ndarray) -> np.ndarray:
    return 0.5 * np.linalg.norm(np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]), axis=1)


def one_vertex() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    v, f = grid(4)
    inside = np.zeros(len(v), dtype=bool)
    inside[CENTRE] = True
    return v, f, inside


def test_midpoint_contour_around_one_vertex_is_a_loop_of_edge_middles():
    v, f, inside = one_vertex()
    c = midpoint_contour(f, inside)
    assert len(c.chains) == 1 and c.closed == [True] and len(c.chains[0]) == 6
    assert np.all(c.inner == CENTRE) and np.all(c.t == 0.5)
    points = c.points(v)
    assert np.allclose(points, 0.5 * (v[CENTRE] + v[c.outer]))
    ((loop, closed),) = c.polylines(v)
    assert closed and len(np.unique(loop, axis=0)) == 6


def test_midpoint_contour_of_a_strip_is_an_open_chain_from_border_to_border():
    v, f = grid(4)
    inside = v[:, 0] <= 1  # two columns of vertices
    c = midpoint_contour(f, inside)
    assert c.closed == [False] and len(c.chains[0]) == len(c.inner)
    ends = c.points(v)[c.chains[0][[0, -1]]]
    assert sorted(ends[:, 1]) == [0.0, 4.0]  # on the lower and upper border
    assert np.allclose(c.points(v)[:, 0], 1.5)  # the middles of the edges from x = 1 to x = 2


def test_chain_segments_gives_open_chains_then_loops():
    chains, closed = chain_segments(6, np.array([[3, 4], [4, 5], [5, 3], [0, 1], [1, 2]]))
    assert [c.tolist() for c in chains] == [[0, 1, 2], [3, 4, 5]] and closed == [False, True]
    chains, closed = chain_segments(2, np.zeros((0, 2)))
    assert [c.tolist() for c in chains] == [[0], [1]] and closed == [False, False]


def test_kept_runs_cut_polylines_where_points_are_dropped():
    points = np.arange(15, dtype=float).reshape(5, 3)
    loop = [np.arange(5)]
    whole = kept_runs(points, loop, [True], np.ones(5, dtype=bool))
    assert len(whole) == 1 and np.array_equal(whole[0], points[[0, 1, 2, 3, 4, 0]])
    ok = np.array([True, True, False, True, True])
    (run,) = kept_runs(points, loop, [True], ok)  # the loop opened at the dropped point
    assert np.array_equal(run, points[[3, 4, 0, 1]])
    assert [r.tolist() for r in kept_runs(points, loop, [False], ok)] == [
        points[[0, 1]].tolist(),
        points[[3, 4]].tolist(),
    ]
    c = EdgeContour(np.array([0, 0]), np.array([1, 2]), np.array([0.5, 0.5]), [np.arange(2)], [False])
    keep = np.array([True, True, False])
    v = np.eye(3)
    assert len(c.drawn(v)) == 1 and c.drawn(v, keep) == []


def test_contour_on_edges_finds_the_edge_and_position_of_every_point():
    v, f, inside = one_vertex()
    region = np.where(inside, 7, -1)
    t = np.linspace(0.2, 0.7, 6)
    mid = midpoint_contour(f, inside)
    order = mid.chains[0]
    points = t[:, None] * v[CENTRE] + (1 - t)[:, None] * v[mid.outer[order]]
    c = contour_on_edges(v, f, region, [Boundary(points, True, 7)])
    assert np.array_equal(c.outer, mid.outer[order]) and np.allclose(c.t, t) and c.closed == [True]
    assert np.allclose(c.points(v), points)
    empty = contour_on_edges(v, f, region, [])
    assert empty.chains == [] and len(empty.inner) == 0
    with pytest.raises(ValueError, match="away from every region edge"):
        contour_on_edges(v, f, region, [Boundary(points + [0.0, 0.0, 0.3], True, 7)])
    with pytest.raises(ValueError, match="region 3 matches no edge"):
        contour_on_edges(v, f, region, [Boundary(points, True, 3)])


def test_cut_along_keeps_the_area_and_splits_it_at_the_contour():
    v, f, inside = one_vertex()
    c = midpoint_contour(f, inside)
    cv, cf, side, origin = cut_along(v, f, inside, c)
    areas = triangle_areas(cv, cf)
    assert areas.sum() == pytest.approx(16.0) and np.all(areas > 0)
    assert np.all(side[cf] == side[cf][:, :1])  # every new face on one side
    assert areas[side[cf[:, 0]]].sum() == pytest.approx(6 * 0.5 / 4)  # the corner quarter of 6 faces
    assert np.array_equal(np.unique(origin), np.arange(len(f)))
    for k in range(len(cf)):  # every new face lies in the face it comes from
        corners = f[origin[k]]
        lo, hi = v[corners].min(axis=0) - 1e-12, v[corners].max(axis=0) + 1e-12
        assert np.all((cv[cf[k]] >= lo) & (cv[cf[k]] <= hi))
    shifted = EdgeContour(c.inner, c.outer, np.full(len(c.t), 0.25), c.chains, c.closed)
    cv, cf, side, _ = cut_along(v, f, inside, shifted)
    # the points a quarter of the way from the outer ends: 3/4 of each edge inside
    assert triangle_areas(cv, cf)[side[cf[:, 0]]].sum() == pytest.approx(6 * 0.5 * 0.75**2)
