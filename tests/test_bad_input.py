"""Bad meshes and bad parameters give a PyMeshLabException that says what is wrong, never a
crash. Each case runs in its own process (conftest.run_isolated)."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import run_isolated
from synthetic import cube, icosphere

STAGE1 = "compute_scalar_feature_weights_by_hinge_angle"


def _tetra():
    return (
        np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float),
        np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]),
    )


def _bad_meshes():
    v, f = _tetra()
    nan = v.copy()
    nan[2, 1] = np.nan
    inf = v.copy()
    inf[3, 0] = np.inf
    collinear = np.vstack([v, [[2, 0, 0]]])  # vertex 4 on the line through vertices 0 and 1
    # Duplicated vertices: a cube whose faces do not share vertices (a triangle soup).
    cv, cf = cube(1)
    soup_v = cv[cf.reshape(-1)]
    soup_f = np.arange(len(soup_v)).reshape(-1, 3)
    nonmanifold_f = np.vstack([f, [[0, 1, 2]]])  # edge (0, 1) now has three faces
    flipped_f = f.copy()
    flipped_f[0] = flipped_f[0, ::-1]
    # Each case: (vertices, faces) and the words the error must contain.
    return {
        "point cloud": ((v, None), "no faces"),
        "single triangle": ((v[:3], np.array([[0, 1, 2]])), "no interior edge"),
        "NaN coordinate": ((nan, f), "NaN or infinite"),
        "infinite coordinate": ((inf, f), "NaN or infinite"),
        "zero-area face": ((collinear, np.vstack([f, [[0, 1, 4]]])), "zero area"),
        "duplicate vertices": ((soup_v, soup_f), "Remove Duplicate Vertices"),
        "non-manifold edge": ((v, nonmanifold_f), "non-manifold"),
        "inconsistent orientation": ((v, flipped_f), "Re-Orient"),
        # Squared areas overflow a double: named as out of range, not as zero-area faces.
        "huge coordinates": ((v * 1e150, f), "out of the range"),
        "tiny coordinates": ((v * 1e-150, f), "out of the range"),
    }


CASES = _bad_meshes()


@pytest.mark.parametrize("case", list(CASES))
def test_bad_mesh_gives_clear_error(mesh_file, case):
    (v, f), expected = CASES[case]
    as_arrays = not np.isfinite(v).all() or not 1e-30 < np.abs(v).max() < 1e30
    # MeshLab's file readers drop NaN vertices (and the PLY files of the tests are single
    # precision): those cases reach pymeshlab as arrays.
    run = run_isolated(mesh_file.arrays(v, f) if as_arrays else mesh_file(v, f), STAGE1)
    assert run.returncode == 0, f"the filter crashed (exit {run.returncode}):\n{run.stderr[-2000:]}"
    assert run.error is not None, f"no error for {case}: {run.result}"
    assert expected.lower() in run.error.lower(), run.error


def test_empty_mesh_gives_clear_error():
    run = run_isolated(None, STAGE1)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.error and "empty" in run.error.lower()


@pytest.mark.parametrize(
    "params, expected",
    [
        (dict(percentile=0.0), "percentile"),
        (dict(percentile=150.0), "percentile"),
        (dict(percentile=float("nan")), "percentile"),
        (dict(denoise_iterations=-2), "denoise_iterations"),
        (dict(radius=-1.0), "radius"),
        (dict(radius=1e6), "radius"),
        (dict(denoise_iterations=101), "denoise_iterations"),
    ],
)
def test_bad_parameters_give_clear_error(mesh_file, params, expected):
    run = run_isolated(mesh_file(*icosphere(1)), STAGE1, **params)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.error_type == "PyMeshLabException"
    assert run.error and expected in run.error, (run.error, run.result)


@pytest.mark.parametrize("params", [dict(feature_kind=2), dict(normalization=-1), dict(orientation=2)])
def test_out_of_range_enums_are_refused(mesh_file, params):
    run = run_isolated(mesh_file(*icosphere(1)), STAGE1, **params)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.error and "not valid" in run.error, (run.error, run.result)


STAGE2 = "compute_selection_raw_feature_regions"
WEIGHTS = [(STAGE1, {})]


def test_stage2_without_quality_says_run_stage1(mesh_file):
    run = run_isolated(mesh_file(*icosphere(2)), STAGE2)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.error and "no vertex quality" in run.error and "Feature Weights" in run.error


@pytest.mark.parametrize(
    "quality, expected",
    [
        ("constant", "same on every vertex"),
        ("nan", "NaN or infinite quality"),
    ],
)
def test_stage2_bad_quality(mesh_file, quality, expected):
    v, f = icosphere(2)
    q = np.full(len(v), 0.5)
    if quality == "nan":
        q = np.linspace(0, 1, len(v))
        q[7] = np.nan
    run = run_isolated(mesh_file.arrays(v, f, quality=q), STAGE2)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.error and expected in run.error, run.error


@pytest.mark.parametrize(
    "params, expected",
    [
        (dict(lambda1=-1.0), "lambda1 and lambda2"),
        (dict(lambda2=-0.5), "lambda1 and lambda2"),
        (dict(nu=-2.0), "nu must be"),
        (dict(dt=0.0), "dt must be > 0"),
        (dict(dt=-0.1), "dt must be > 0"),
        (dict(max_iterations=0), "max_iterations: the iteration cap"),
        (dict(min_region_percent=-1.0), "percentages of the mesh area"),
        (dict(max_hole_percent=150.0), "percentages of the mesh area"),
        (dict(threshold=float("inf")), "threshold: T must be"),
    ],
)
def test_stage2_bad_parameters(mesh_file, params, expected):
    run = run_isolated(mesh_file(*icosphere(2)), STAGE2, before=WEIGHTS, **params)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.error_type == "PyMeshLabException" and expected in run.error, run.error


@pytest.mark.parametrize("case", ["point cloud", "single triangle", "non-manifold edge"])
def test_stage2_bad_meshes(mesh_file, case):
    (v, f), expected = CASES[case]
    q = np.linspace(0, 1, len(v))
    run = run_isolated(mesh_file.arrays(v, f, quality=q), STAGE2)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.error and expected.lower() in run.error.lower(), run.error


def test_stage2_empty_mesh():
    run = run_isolated(None, STAGE2)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.error
