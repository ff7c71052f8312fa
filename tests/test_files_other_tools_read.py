"""What save() writes is read by the other programs the README names: pymeshlab (as MeshLab
reads it) and trimesh. Each README claim about a reader is checked here (MeshLab desktop itself
in the GUI test)."""

from __future__ import annotations

import numpy as np
import pymeshlab
import pytest

import meshlab_featreg
from conftest import REGISTRY

trimesh = pytest.importorskip("trimesh")


@pytest.fixture(scope="module")
def lion(tmp_path_factory):
    path = REGISTRY / "lion-head.off"
    if not path.is_file():
        pytest.skip("registry meshes missing: run 'make meshes'")
    out = tmp_path_factory.mktemp("saved")
    r = meshlab_featreg.extract(path)
    r.save(out / "obj" / "lion")
    r.save(out / "ply" / "lion", polylines="ply")
    return r, out


def _segments(polylines: list[np.ndarray]) -> int:
    return sum(len(p) - 1 for p in polylines)  # closed loops repeat their first point


def _pymeshlab_read(path) -> dict[str, np.ndarray]:
    """What pymeshlab reads from ``path``: vertices, faces, edges and quality (if any)."""
    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(str(path))
    m = ms.current_mesh()
    return {
        "vertices": m.vertex_matrix(),
        "faces": m.face_matrix(),
        "edges": m.edge_matrix(),
        "quality": m.vertex_scalar_array() if m.has_vertex_scalar() else None,
    }


@pytest.mark.parametrize("fmt", ["obj", "ply"])
def test_pymeshlab_reads_every_polyline_segment(lion, fmt):
    r, out = lion
    for kind in r.kinds:
        for stem, lines in (
            (f"{kind}_boundaries", r.boundaries[kind]),
            ({"convex": "ridges", "concave": "ravines"}[kind], r.curves[kind]),
        ):
            m = _pymeshlab_read(out / fmt / f"lion_{stem}.{fmt}")
            assert len(m["edges"]) == _segments(lines) > 0, stem
            assert len(m["vertices"]) == sum(len(p) - np.allclose(p[0], p[-1]) for p in lines)


def test_trimesh_reads_every_segment_of_the_ply_polylines(lion):
    r, out = lion
    path = trimesh.load(out / "ply" / "lion_ridges.ply")
    assert isinstance(path, trimesh.path.Path3D)
    assert sum(len(e.points) - 1 for e in path.entities) == _segments(r.curves["convex"])
    assert np.allclose(np.vstack([p for p in r.curves["convex"]]).min(axis=0), path.vertices.min(axis=0))


def test_trimesh_reads_obj_polylines_as_points_only(lion):
    """The README's reason for polylines="ply": trimesh drops OBJ ``l`` lines."""
    r, out = lion
    loaded = trimesh.load(out / "obj" / "lion_ridges.obj")
    assert not isinstance(loaded, trimesh.path.Path3D)


def test_features_ply_in_trimesh_and_pymeshlab(lion):
    r, out = lion
    mesh = trimesh.load(out / "obj" / "lion_features.ply", process=False)
    assert np.allclose(mesh.vertices, r.vertices) and np.array_equal(mesh.faces, r.faces)
    data = mesh.metadata["_ply_raw"]["vertex"]["data"]
    for kind in r.kinds:
        assert np.array_equal(np.asarray(data[f"{kind}_smooth_region"]).ravel(), r.regions[kind])
        assert np.allclose(np.asarray(data[f"{kind}_weight"]).ravel(), r.weights[kind])
    m = _pymeshlab_read(out / "obj" / "lion_features.ply")
    assert len(m["faces"]) == len(r.faces) and m["quality"] == pytest.approx(r.weights[r.kinds[0]])


def test_read_result_reads_the_ply_polylines(lion):
    r, out = lion
    back = meshlab_featreg.read_result(out / "ply" / "lion")
    for kind in r.kinds:
        assert back.boundary_regions[kind] == r.boundary_regions[kind]
        for got, expected in (
            (back.boundaries[kind], r.boundaries[kind]),
            (back.curves[kind], r.curves[kind]),
        ):
            assert len(got) == len(expected)
            assert all(np.array_equal(a, b) for a, b in zip(got, expected))
    with pytest.raises(ValueError, match="polylines"):
        r.save(out / "bad" / "lion", polylines="svg")
