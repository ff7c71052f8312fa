"""Stage 3's cut_mesh: the mesh cut along the smooth boundaries, whose faces are exactly the
smooth regions (issue "What users see"): invariants on registry meshes and on jagged selections
of spheres, the all-stages filter, a .mlx round trip, extract() and the files it saves."""

from __future__ import annotations

import numpy as np
import pymeshlab
import pytest
from scipy.spatial import cKDTree

import meshlab_featreg
from conftest import REGISTRY, run_module, synthetic
from meshlab_featreg.io import read_ply_elements

STAGE1 = "compute_scalar_feature_weights_by_hinge_angle"
STAGE2 = "compute_selection_raw_feature_regions"
STAGE3 = "compute_selection_smooth_feature_regions"
ALL = "compute_feature_regions_and_curves"
REGISTRY_MESHES = ["lion-head", "fandisk", "rotor", "mannequin-devil", "bunny00", "anchor_dense"]


def _registry(name: str) -> pymeshlab.MeshSet:
    path = REGISTRY / f"{name}.off"
    if not path.is_file():
        pytest.skip("registry meshes missing: run 'make meshes'")
    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(str(path))
    return ms


def _face_areas(v: np.ndarray, f: np.ndarray) -> np.ndarray:
    return 0.5 * np.linalg.norm(np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]), axis=1)


def _region_border_vertices(f: np.ndarray, inside: np.ndarray) -> np.ndarray:
    """The vertices of the edges between an inside and an outside face."""
    edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    side = np.tile(inside, 3)
    order = np.lexsort((edges[:, 1], edges[:, 0]))
    edges, side = edges[order], side[order]
    same = np.all(edges[1:] == edges[:-1], axis=1)
    pairs = np.flatnonzero(same & (side[1:] != side[:-1]))
    return np.unique(edges[pairs].ravel())


def check_cut_layer(ms: pymeshlab.MeshSet, source_id: int, cut_id: int, boundary_id: int) -> None:
    """Every invariant of a cut layer against its source mesh and the boundary layer."""
    src, cut, bnd = ms.mesh(source_id), ms.mesh(cut_id), ms.mesh(boundary_id)
    v, f = cut.vertex_matrix(), cut.face_matrix()
    diag = src.bounding_box().diagonal()
    # The source's vertices first, unchanged.
    assert np.array_equal(v[: src.vertex_number()], src.vertex_matrix())
    # Area (relative 1e-9) and no face of zero area.
    a_src, a_cut = _face_areas(src.vertex_matrix(), src.face_matrix()), _face_areas(v, f)
    assert abs(a_cut.sum() - a_src.sum()) <= 1e-9 * a_src.sum()
    assert a_cut.min() > 0
    # Face attribute = face selection; vertex selection = corners of the selected faces.
    region = np.rint(cut.face_custom_scalar_attribute_array("featreg_smooth_region")).astype(int)
    inside = region >= 0
    assert np.array_equal(cut.face_selection_array(), inside)
    corners = np.zeros(len(v), dtype=bool)
    corners[f[inside].ravel()] = True
    assert np.array_equal(cut.vertex_selection_array(), corners)
    # The source's regions; one whose contour has shrunk to its vertices has no area left.
    src_region = np.rint(src.vertex_custom_scalar_attribute_array("featreg_smooth_region")).astype(int)
    assert set(np.unique(region)) <= set(np.unique(src_region)) | {-1}
    for r in set(np.unique(src_region)) - set(np.unique(region)):
        assert np.count_nonzero(src_region == r) <= 2, r  # a region of one or two vertices
    # The regions' border is the boundary polyline, point for point (within 1e-9 of the diagonal).
    border = v[_region_border_vertices(f, inside)]
    points = bnd.vertex_matrix()
    assert len(border) > 0
    assert cKDTree(points).query(border)[0].max() <= 1e-9 * diag
    off = np.flatnonzero(cKDTree(border).query(points)[0] > 1e-9 * diag)
    # A point off the border is the tip of a spike of zero area (the polyline goes to it from a
    # point on a vertex, a snapped one, and comes back to the same point), or a point of a loop
    # that has shrunk onto its one inside vertex (a region of one vertex).
    edges = bnd.edge_matrix()
    for i in off:
        ends = edges[(edges == i).any(axis=1)].ravel()
        neighbours = points[ends[ends != i]]
        assert len(neighbours) == 2 and np.allclose(neighbours[0], neighbours[1], atol=1e-9 * diag), i
    # A manifold mesh, as the source (last: MeshLab's measure changes the selection).
    ms.set_current_mesh(cut_id)
    topo = ms.get_topological_measures()
    ms.set_current_mesh(source_id)
    assert topo["non_two_manifold_edges"] == 0 and topo["non_two_manifold_vertices"] == 0
    assert topo["unreferenced_vertices"] == 0


@pytest.mark.parametrize("name", REGISTRY_MESHES)
@pytest.mark.parametrize("kind", [0, 1])
def test_cut_layer_invariants_on_registry_meshes(name, kind):
    ms = _registry(name)
    ms.apply_filter(STAGE1, feature_kind=kind)
    ms.apply_filter(STAGE2)
    if not np.any(ms.current_mesh().vertex_selection_array()):
        pytest.skip("no region of this kind")
    ms.apply_filter(STAGE3, cut_mesh=True)
    assert ms.mesh_number() == 3 and ms.current_mesh_id() == 0
    label = ms.mesh(1).label()
    assert label == f"{name} {'convex' if kind == 0 else 'concave'} regions (cut)", label
    check_cut_layer(ms, 0, 1, 2)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_cut_layer_invariants_on_jagged_sphere_selections(seed):
    """Three caps with jagged edges (one-vertex spikes and notches) selected by hand."""
    v, f = synthetic.icosphere(5)
    rng = np.random.default_rng(seed)
    centres = rng.normal(size=(3, 3))
    centres /= np.linalg.norm(centres, axis=1)[:, None]
    near = (v @ centres.T).max(axis=1) > 0.8 + rng.uniform(-0.04, 0.04, len(v))
    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(v, f, v_scalar_array=near.astype(float)))
    ms.compute_selection_by_condition_per_vertex(condselect="q > 0.5")
    assert ms.current_mesh().vertex_selection_array().sum() == near.sum()
    r = ms.apply_filter(STAGE3, cut_mesh=True)
    assert r["regions"] >= 2
    check_cut_layer(ms, 0, 1, 2)


def test_all_stages_cut_layers_equal_the_chain():
    whole = _registry("lion-head")
    whole.apply_filter(ALL, cut_mesh=True)
    labels = [whole.mesh(i).label() for i in range(whole.mesh_number())]
    assert labels[1:] == [
        "lion-head convex regions (cut)",
        "lion-head convex boundaries",
        "lion-head ridges",
        "lion-head concave regions (cut)",
        "lion-head concave boundaries",
        "lion-head ravines",
    ]
    for kind, cut_id in ((0, 1), (1, 4)):
        chain = _registry("lion-head")
        chain.apply_filter(STAGE1, feature_kind=kind)
        chain.apply_filter(STAGE2)
        chain.apply_filter(STAGE3, cut_mesh=True)
        a, b = whole.mesh(cut_id), chain.mesh(1)
        assert np.array_equal(a.vertex_matrix(), b.vertex_matrix())
        assert np.array_equal(a.face_matrix(), b.face_matrix())
        assert np.array_equal(
            a.face_custom_scalar_attribute_array("featreg_smooth_region"),
            b.face_custom_scalar_attribute_array("featreg_smooth_region"),
        )
    # Without cut_mesh, no cut layer.
    plain = _registry("lion-head")
    plain.apply_filter(ALL)
    assert plain.mesh_number() == 5


def test_cut_mesh_survives_a_filter_script_round_trip(tmp_path):
    ms = _registry("fandisk")
    ms.apply_filter(STAGE1, feature_kind=0)
    ms.apply_filter(STAGE2)
    ms.apply_filter(STAGE3, cut_mesh=True)
    script = tmp_path / "cut.mlx"
    ms.save_filter_script(str(script))
    assert 'name="cut_mesh"' in script.read_text() and 'value="true"' in script.read_text()
    replay = _registry("fandisk")
    replay.load_filter_script(str(script))
    replay.apply_filter_script()
    assert replay.mesh_number() == 3
    assert np.array_equal(replay.mesh(1).face_matrix(), ms.mesh(1).face_matrix())
    check_cut_layer(replay, 0, 1, 2)


def test_extract_returns_and_saves_the_cut_meshes(tmp_path):
    path = REGISTRY / "fandisk.off"
    if not path.is_file():
        pytest.skip("registry meshes missing: run 'make meshes'")
    r = meshlab_featreg.extract(path, cut_mesh=True)
    plain = meshlab_featreg.extract(path)
    assert plain.cut_meshes == {}
    for kind in r.kinds:
        assert np.array_equal(r.regions[kind], plain.regions[kind])
        cut = r.cut_meshes[kind]
        assert np.array_equal(cut.vertices[: len(r.vertices)], r.vertices)
        assert set(np.unique(cut.face_region)) == set(np.unique(r.regions[kind])) | {-1}
        area = _face_areas(r.vertices, r.faces).sum()
        assert abs(_face_areas(cut.vertices, cut.faces).sum() - area) <= 1e-9 * area
    paths = r.save(tmp_path / "fandisk")
    back = meshlab_featreg.read_result(tmp_path / "fandisk")
    for kind in r.kinds:
        file = tmp_path / f"fandisk_{kind}_regions_cut.ply"
        assert file in paths
        assert np.array_equal(back.cut_meshes[kind].faces, r.cut_meshes[kind].faces)
        assert np.array_equal(back.cut_meshes[kind].face_region, r.cut_meshes[kind].face_region)
        # pymeshlab reads the faces and their colours; the face property is ours (read_ply_elements).
        ms = pymeshlab.MeshSet()
        ms.load_new_mesh(str(file))
        colors = np.rint(ms.current_mesh().face_color_matrix()[:, :3] * 255).astype(int)
        inside = r.cut_meshes[kind].face_region >= 0
        assert ms.current_mesh().face_number() == len(inside)
        assert len({tuple(c) for c in colors[inside]}) == 1 and len({tuple(c) for c in colors[~inside]}) == 1
        assert tuple(colors[inside][0]) != tuple(colors[~inside][0])
        _, _, _, face_props = read_ply_elements(file)
        assert np.array_equal(face_props["smooth_region"], r.cut_meshes[kind].face_region)
    with pytest.raises(TypeError, match="cut_mesh"):
        meshlab_featreg.extract(path, cut_mesh=2)


def test_cut_ply_reads_in_trimesh(tmp_path):
    trimesh = pytest.importorskip("trimesh")
    path = REGISTRY / "lion-head.off"
    if not path.is_file():
        pytest.skip("registry meshes missing: run 'make meshes'")
    r = meshlab_featreg.extract(path, kinds="convex", cut_mesh=True)
    r.save(tmp_path / "lion")
    mesh = trimesh.load(tmp_path / "lion_convex_regions_cut.ply", process=False)
    cut = r.cut_meshes["convex"]
    assert np.allclose(mesh.vertices, cut.vertices) and np.array_equal(mesh.faces, cut.faces)
    region = mesh.metadata["_ply_raw"]["face"]["data"]["smooth_region"]
    assert np.array_equal(np.asarray(region).ravel(), cut.face_region)
    inside = cut.face_region >= 0
    assert len(np.unique(mesh.visual.face_colors[inside], axis=0)) == 1


def test_command_line_takes_cut_mesh_as_a_switch(tmp_path):
    path = REGISTRY / "fandisk.off"
    if not path.is_file():
        pytest.skip("registry meshes missing: run 'make meshes'")
    p = run_module("extract", str(path), "-o", str(tmp_path / "f"), "--param", "cut_mesh=true")
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "f_convex_regions_cut.ply").is_file()
    p = run_module("extract", str(path), "-o", str(tmp_path / "g"), "--param", "cut_mesh=maybe")
    assert p.returncode == 2 and "cut_mesh must be 1 or 0" in p.stderr, p.stderr
