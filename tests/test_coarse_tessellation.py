"""Coarse CAD tessellations (vertices only on the curves that bound the faces): stage 1 tells
them (``coarse_tessellation``), and ``extract`` runs the stages on a copy with its long edges
split, so that a faceted cylinder gives one ridge on each rim, not one region of the whole mesh;
meshes that are not coarse are taken as given; ``refine`` is checked like every argument."""

from __future__ import annotations

import numpy as np
import pymeshlab
import pytest

import meshlab_featreg
from meshlab_featreg import analysis
from meshlab_featreg.io import write_ply
from meshlab_featreg.names import STAGE1
from meshlab_featreg.pipeline import check_refine
from synthetic import bumpy_sphere, cube, domed_cylinder, faceted_cone, faceted_cylinder, icosphere
from test_cli import cli
from test_render import read_obj_polylines


def stage1(v: np.ndarray, f: np.ndarray) -> dict:
    """What the stage 1 filter returns on the mesh (v, f)."""
    meshlab_featreg.load()
    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(v, f))
    return ms.apply_filter(STAGE1)


def rim_distances(points: np.ndarray) -> np.ndarray:
    """Distance of each point of a faceted_cylinder(16) curve from the rim polygon nearest it:
    height from the nearer cap's plane, and radius off the polygon (between cos(pi/16) and 1)."""
    height = np.minimum(np.abs(points[:, 2]), np.abs(points[:, 2] - 1.0))
    radius = np.hypot(points[:, 0], points[:, 1])
    off = np.maximum(np.cos(np.pi / 16) - radius, 0) + np.maximum(radius - 1.0, 0)
    return np.hypot(height, off)


def test_stage1_tells_a_coarse_cad_tessellation():
    v, f = faceted_cylinder(16)
    out = stage1(v, f)
    # The 13 fan edges of each cap and the 16 facet diagonals are flat: 42 of the 90 edges.
    assert out["flat_edge_share"] == pytest.approx(42 / 90)
    assert out["spanning_share"] == 1.0  # every vertex is on a rim
    assert out["coarse_tessellation"] is True
    assert out["refine_percent"] > 0
    for not_coarse in (cube(6), bumpy_sphere(3, subdivisions=3)):
        out = stage1(*not_coarse)
        assert out["coarse_tessellation"] is False


def test_a_faceted_cylinder_gives_one_ridge_on_each_rim():
    v, f = faceted_cylinder(16)
    r = meshlab_featreg.extract((v, f))
    assert r.prepared is not None and len(r.prepared.vertices) > 10 * len(v)
    assert np.array_equal(r.prepared.vertices[: len(v)], v)
    assert len(r.curves["convex"]) == 2 and not r.curves["concave"]
    for ridge in r.curves["convex"]:
        assert rim_distances(ridge).max() < 0.01  # on the rim (the diagonal is 2.24)
        assert np.ptp(ridge[:, 2]) < 0.01  # one rim each
    truth = analysis.crease_segments(v, f, 45.0)
    precision, recall = analysis.precision_recall(r.curves["convex"], truth["convex"], 0.02, 0.005)
    assert precision == 1.0 and recall > 0.99
    # The per-vertex results are those of the mesh's own vertices: all on the rims.
    assert r.regions["convex"].shape == (len(v),) and (r.regions["convex"] >= 0).all()
    assert r.weights["convex"].shape == (len(v),)
    assert r.summary()["prepared_vertices"] == len(r.prepared.vertices)
    assert "prepared copy" in repr(r)
    # As given, the regions cover the whole mesh and no ridge follows a rim.
    given = meshlab_featreg.extract((v, f), refine="off")
    assert given.prepared is None
    assert not given.curves["convex"] or max(rim_distances(c).max() for c in given.curves["convex"]) > 0.05


def test_meshes_that_are_not_coarse_are_taken_as_given():
    for v, f in (cube(6), bumpy_sphere(3, subdivisions=3)):
        r = meshlab_featreg.extract((v, f))
        assert r.prepared is None and r.summary()["prepared_vertices"] is None
        given = meshlab_featreg.extract((v, f), refine="off")
        for kind in r.kinds:
            assert np.array_equal(r.regions[kind], given.regions[kind])
            assert len(r.curves[kind]) == len(given.curves[kind])


def rim_ridges(v: np.ndarray, f: np.ndarray, rims: int) -> meshlab_featreg.FeatureResult:
    """extract() of (v, f), checked to run on a refined copy and to give one ridge on each of its
    ``rims`` creases (precision 1 and recall above 0.99 within 2% of the diagonal) and no ravine."""
    r = meshlab_featreg.extract((v, f))
    assert r.prepared is not None
    assert len(r.curves["convex"]) == rims and not r.curves["concave"]
    truth = analysis.crease_segments(v, f, 45.0)
    tolerance = 0.02 * np.linalg.norm(np.ptp(v, axis=0))
    precision, recall = analysis.precision_recall(
        r.curves["convex"], truth["convex"], tolerance, tolerance / 8
    )
    assert precision == 1.0 and recall > 0.99
    return r


def test_a_finely_faceted_cylinder_gives_its_rims_not_its_seams():
    # Refined, its 64 seams (5.6 degrees) hold far more vertices than its rims, but stage 1's
    # crease share is of the vertices that bend: one ridge along every seam before.
    v, f = faceted_cylinder(64, height=2.0)
    r = rim_ridges(v, f, 2)
    # And exactly on the rims: the skeleton runs along their sharp edges, whose points the
    # smoothing keeps (it pulled the loops up to 0.017 inside, a third of a refined edge).
    for ridge in r.curves["convex"]:
        assert np.minimum(np.abs(ridge[:, 2]), np.abs(ridge[:, 2] - 2.0)).max() < 1e-9
        assert np.hypot(ridge[:, 0], ridge[:, 1]).min() > np.cos(np.pi / 64) - 1e-9


def test_a_cone_fanned_from_its_apex_is_coarse_by_its_vertices_on_the_rim():
    v, f = faceted_cone(48)
    out = stage1(v, f)
    assert out["spanning_share"] == 0.0  # each face has the apex or the base's centre as a corner
    assert out["crease_vertex_share"] == pytest.approx(48 / 50)
    assert out["coarse_tessellation"] is True
    rim_ridges(v, f, 1)


def test_long_flat_facets_under_a_fine_dome_are_coarse_by_their_area():
    # The dome holds most of the edges, none of them flat; the facets and the base hold most of
    # the edges' length and of the area, from crease to crease.
    v, f = domed_cylinder()
    out = stage1(v, f)
    assert out["flat_edge_share"] < 0.2
    assert out["long_face_share"] > 0.9 and out["flat_edge_length_share"] > 0.3
    assert out["spanning_share"] < 0.05 and out["spanning_area_share"] > 0.6
    assert out["coarse_tessellation"] is True
    rim_ridges(v, f, 2)


def test_a_noisy_coarse_mesh_is_not_coarse():
    # Long faces over all of its area, but no flat edge: a coarse scan or sculpt.
    v, f = icosphere(2)
    out = stage1(analysis.add_normal_noise(v, f, 0.1, seed=2), f)
    assert out["long_face_share"] == 1.0 and out["flat_edge_length_share"] < 0.01
    assert out["coarse_tessellation"] is False


def test_an_explicit_refine_splits_any_mesh():
    v, f = cube(2)
    r = meshlab_featreg.extract((v, f), refine=10)
    assert r.prepared is not None and len(r.prepared.vertices) > len(v)
    edges = r.prepared.vertices[r.prepared.faces] - r.prepared.vertices[np.roll(r.prepared.faces, 1, axis=1)]
    assert np.linalg.norm(edges, axis=2).max() <= 0.1 * np.linalg.norm(np.ptp(v, axis=0)) + 1e-9
    assert r.regions["convex"].shape == (len(v),)
    assert '<filter name="Subdivision Surfaces: Midpoint">' in r.script  # the chain that reproduces it


@pytest.mark.parametrize("value", ["auto", "off", 1.5, 2, np.float32(0.5), 100])
def test_refine_accepts(value):
    assert check_refine(value) == (value if isinstance(value, str) else float(value))


@pytest.mark.parametrize(
    "value, error",
    [("fine", ValueError), (0, ValueError), (-1, ValueError), (float("nan"), ValueError), (101, ValueError),
     (True, TypeError), ([1.5], TypeError), (None, TypeError)],
)  # fmt: skip
def test_refine_refuses(value, error):
    with pytest.raises(error, match="^refine: "):
        meshlab_featreg.extract(cube(1), refine=value)


def test_the_command_line_says_it_refined(tmp_path):
    path = tmp_path / "cylinder.ply"
    write_ply(path, *faceted_cylinder(16))
    done = cli("extract", path, "-o", tmp_path / "out", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert "a coarse CAD tessellation" in done.stdout
    points, ridges = read_obj_polylines(tmp_path / "out_ridges.obj")
    assert len(ridges) == 2 and rim_distances(points).max() < 0.01
    done = cli("extract", path, "-o", tmp_path / "off", "--refine", "off", cwd=tmp_path)
    assert done.returncode == 0 and "prepared by" not in done.stdout and "--refine PCT" in done.stdout
    done = cli("extract", path, "--refine", "0", cwd=tmp_path)
    assert done.returncode == 2 and "--refine" in done.stderr


def test_a_coarse_mesh_whose_edges_are_short_already_runs_once(tmp_path):
    # Two faceted cylinders 1000 apart: coarse, but every edge is far below 1.5% of the diagonal.
    v, f = faceted_cylinder(16)
    v2, f2 = np.vstack([v, v + 1000.0]), np.vstack([f, f + len(v)])
    r = meshlab_featreg.extract((v2, f2))
    assert r.prepared is None and r.preparation == []
    assert r.stats["convex"]["weights"]["coarse_tessellation"] is True
    # An explicit percentage splits them, and the ridges come back to the rims.
    split = meshlab_featreg.extract((v2, f2), refine=0.05)
    assert split.prepared is not None and len(split.curves["convex"]) == 4
    path = tmp_path / "two.ply"
    write_ply(path, v2, f2)
    done = cli("extract", path, "-o", tmp_path / "two", cwd=tmp_path)
    assert done.returncode == 0 and "--refine PCT" in done.stdout, done.stdout
