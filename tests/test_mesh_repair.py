"""Meshes the filters refuse for a defect that a MeshLab filter mends (duplicated vertices,
zero-area faces, non-manifold edges, inconsistent orientations): ``extract`` runs the stages on
a copy that filter repaired, names the repair, and gives the per-vertex results on the mesh's own
vertices; ``repair=False`` refuses them, naming the filter, as the filters themselves do."""

from __future__ import annotations

import numpy as np
import pytest

import meshlab_featreg
from meshlab_featreg.io import write_ply
from synthetic import cube
from test_cli import cli

# The meshes: a cube of 6 x 6 cells a face (not a coarse tessellation, which extract would split).
N = 6
#: The repairs' names in MeshLab's filter scripts.
MENU = {
    "meshing_remove_duplicate_vertices": "Remove Duplicate Vertices",
    "meshing_re_orient_faces_coherently": "Re-Orient all faces coherently",
    "meshing_repair_non_manifold_edges": "Repair non Manifold Edges",
    "meshing_remove_null_faces": "Remove Zero Area Faces",
}


def defective_cubes() -> dict[str, tuple[np.ndarray, np.ndarray, str]]:
    """The cube with each defect: (vertices, faces, the repair it needs)."""
    v, f = cube(N)
    f = np.asarray(f, dtype=np.int64)
    soup_v = v[f.reshape(-1)]  # every face with vertices of its own
    flipped = f.copy()
    flipped[7] = flipped[7, ::-1]
    # A zero-area face: a new vertex at the middle of an edge of face 0, that face split at it
    # into two and a sliver of three collinear vertices glued to the split.
    a, b, c = f[0]
    mid = len(v)
    zero_v = np.vstack([v, (v[a] + v[b]) / 2])
    zero_f = np.vstack([np.delete(f, 0, axis=0), [[a, mid, c], [mid, b, c]]])
    duplicate_face = np.vstack([f, f[:1]])  # its edges now have three faces
    # A sliver: three collinear vertices, the middle one a new vertex used by no other face.
    sliver_v = np.vstack([v, (v[a] + v[b]) / 2])
    sliver_f = np.vstack([f, [[a, b, mid]]])
    return {
        "duplicated vertices": (
            soup_v,
            np.arange(len(soup_v)).reshape(-1, 3),
            "meshing_remove_duplicate_vertices",
        ),
        "inconsistent orientation": (v, flipped, "meshing_re_orient_faces_coherently"),
        "non-manifold edges": (v, duplicate_face, "meshing_repair_non_manifold_edges"),
        "zero-area face": (sliver_v, sliver_f, "meshing_remove_null_faces"),
        "t-vertex": (zero_v, zero_f, ""),  # no defect: the split is a valid mesh
    }


CASES = defective_cubes()


@pytest.mark.parametrize("case", [c for c in CASES if CASES[c][2]])
def test_a_repairable_mesh_is_repaired_and_its_results_are_on_its_own_vertices(case):
    v, f, repair = CASES[case]
    clean = meshlab_featreg.extract(cube(N))
    r = meshlab_featreg.extract((v, f))
    assert r.preparation == [repair] and r.prepared is not None
    assert r.summary()["preparation"] == [repair]
    # The chain replays the repair first, then the all-stages filter, and nothing else.
    names = [b.split('"')[1] for b in r.script.split("<filter name=")[1:]]
    assert names == [MENU[repair], "Feature Regions: All Stages, Convex and Concave"], names
    for kind in r.kinds:
        assert r.weights[kind].shape == (len(v),) and r.regions[kind].shape == (len(v),)
        # Each vertex gets the clean cube's weight at its position (the repaired cube is the cube);
        # the sliver's own vertex, on no face once it is gone, gets 0.
        at = {tuple(p): w for p, w in zip(clean.vertices, clean.weights[kind])}
        assert np.allclose(r.weights[kind], [at.get(tuple(p), 0.0) for p in v], atol=1e-12)
        assert len(r.curves[kind]) == len(clean.curves[kind])
    with pytest.raises(ValueError, match=repair):
        meshlab_featreg.extract((v, f), repair=False)


def test_a_valid_mesh_is_not_repaired():
    v, f, _ = CASES["t-vertex"]
    r = meshlab_featreg.extract((v, f))
    assert r.preparation == [] and r.prepared is None


def mobius_strip(segments: int = 24) -> tuple[np.ndarray, np.ndarray]:
    """A Moebius strip: no orientation of its faces is consistent."""
    t = 2 * np.pi * np.arange(segments) / segments
    v = np.array(
        [
            [(1 + s * np.cos(a / 2)) * np.cos(a), (1 + s * np.cos(a / 2)) * np.sin(a), s * np.sin(a / 2)]
            for a in t
            for s in (-0.3, 0.3)
        ]
    )
    f = []
    for i in range(segments):
        j = (i + 1) % segments
        b0, b1 = (2 * j, 2 * j + 1) if j else (1, 0)  # the half twist joins the ends crosswise
        f += [[2 * i, b0, 2 * i + 1], [2 * i + 1, b0, b1]]
    return v, np.array(f)


def test_what_no_repair_mends_is_still_refused():
    with pytest.raises(ValueError, match="no interior edge"):
        meshlab_featreg.extract((np.eye(3), [[0, 1, 2]]))
    # Re-orienting cannot make a Moebius strip consistent: tried once, then refused.
    with pytest.raises(ValueError, match="meshing_re_orient_faces_coherently"):
        meshlab_featreg.extract(mobius_strip())


def test_the_command_line_repairs_unless_told_not_to(tmp_path):
    v, f, repair = CASES["non-manifold edges"]
    write_ply(tmp_path / "part.ply", v, f)
    done = cli("extract", "part.ply", "-o", "out/part", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert f"prepared by {repair}" in done.stdout
    refused = cli("extract", "part.ply", "-o", "out/again", "--no-repair", cwd=tmp_path)
    assert refused.returncode == 1 and repair in refused.stderr


def test_vertex_map_finds_the_first_copy_vertex_at_each_position():
    from meshlab_featreg.pipeline import _vertex_map

    rng = np.random.default_rng(5)
    copy = rng.integers(0, 3, (200, 3)).astype(float)  # many vertices share a position
    given = np.vstack([copy[rng.permutation(200)], rng.integers(3, 5, (10, 3))])  # 10 not in the copy
    at = _vertex_map(given, copy)
    assert np.all(at[-10:] == -1)
    for p, i in zip(given[:-10], at[:-10], strict=True):
        assert i == np.flatnonzero(np.all(copy == p, axis=1))[0]
    assert np.all(_vertex_map(given, copy[:0]) == -1)
    # A copy that starts with the given vertices (faces removed, edges split): vertex i is vertex i.
    assert np.array_equal(_vertex_map(copy, np.vstack([copy, given[:5]])), np.arange(len(copy)))
    # Within a tolerance (a merge moved them): the nearest copy vertex, and -1 beyond it.
    apart = np.arange(30, dtype=float).reshape(10, 3)  # distinct points
    moved = apart + 1e-4
    assert np.array_equal(_vertex_map(moved, apart, tolerance=1e-3), np.arange(10))
    assert np.all(_vertex_map(moved, apart, tolerance=1e-5) == -1)


def unstitched_cube(jitter: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
    """The cube with each of its six faces a patch of its own vertices, those on the outlines
    moved by up to ``jitter`` (rounding, as a face-by-face export leaves them)."""
    v, f = cube(N)
    f = np.asarray(f, dtype=np.int64)
    n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    axis = np.argmax(np.abs(n), axis=1)
    patch = 2 * axis + (n[np.arange(len(n)), axis] > 0)
    rng = np.random.default_rng(0)
    vs, fs, base = [], [], 0
    for p in range(6):
        used, local = np.unique(f[patch == p].reshape(-1), return_inverse=True)
        vs.append(v[used] + rng.uniform(-jitter, jitter, (len(used), 3)))
        fs.append(local.reshape(-1, 3) + base)
        base += len(used)
    return np.vstack(vs), np.vstack(fs)


def test_unstitched_patches_are_merged_and_their_results_are_on_their_own_vertices():
    """A cube whose six faces are patches with their own copies of the outline vertices, off by
    up to 1e-6: stage 1 finds every outline vertex close to another border vertex (the creases
    are borders there, without weight, so the stages alone find no feature), and extract merges
    them on its copy, then finds the clean cube's ridges; every vertex of the mesh as given, the
    patches' copies too, gets the weight of the merged vertex within the tolerance."""
    v, f = unstitched_cube()
    clean = meshlab_featreg.extract(cube(N))
    r = meshlab_featreg.extract((v, f))
    assert r.preparation and r.preparation[0].startswith("meshing_merge_close_vertices")
    names = [b.split('"')[1] for b in r.script.split("<filter name=")[1:]]
    assert names == ["Merge Close Vertices", "Feature Regions: All Stages, Convex and Concave"], names
    assert len(r.curves["convex"]) == len(clean.curves["convex"]) > 0
    assert r.counts()["convex"]["regions"] == 1 and len(r.curves["concave"]) == 0
    outline = np.sum(np.isclose(v, 0, atol=1e-5) | np.isclose(v, N, atol=1e-5), axis=1) >= 2  # on its edges
    assert outline.sum() > 0 and (r.regions["convex"][outline] >= 0).all()
    from scipy.spatial import cKDTree

    nearest = cKDTree(clean.vertices).query(v)[1]
    assert np.allclose(r.weights["convex"], clean.weights["convex"][nearest], atol=1e-3)
    as_given = meshlab_featreg.extract((v, f), repair=False)
    assert as_given.preparation == [] and len(as_given.curves["convex"]) == 0


def test_stage_one_reports_unstitched_patches(mesh_file):
    """The stage 1 filter on the unstitched cube: ``border_edges`` counts the patches' outlines
    and ``seam_vertices`` their vertices, each of which has a copy on the next patch within
    ``seam_tolerance`` (0.001 mean border edge lengths); the cube itself has none."""
    from conftest import load

    v, f = unstitched_cube()
    r = load(mesh_file(v, f)).apply_filter("compute_scalar_feature_weights_by_hinge_angle")
    edges = np.sort(np.vstack([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    _, count = np.unique(edges, axis=0, return_counts=True)
    assert r["border_edges"] == (count == 1).sum() == 6 * 4 * N
    outline = np.sum(np.isclose(v, 0, atol=1e-5) | np.isclose(v, N, atol=1e-5), axis=1) >= 2  # on its edges
    assert r["seam_vertices"] == outline.sum() == 6 * 4 * N
    assert r["seam_tolerance"] == pytest.approx(1e-3, rel=1e-3)  # unit cells
    r = load(mesh_file(*cube(N))).apply_filter("compute_scalar_feature_weights_by_hinge_angle")
    assert r["seam_vertices"] == 0 and r["seam_tolerance"] == 0
