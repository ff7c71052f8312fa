"""The Python API (meshlab_featreg.extract and FeatureResult): the same results as applying the
four stage filters one by one through pymeshlab, every kind of mesh input, presets and
parameters, timings, the files of save(), the picture of render(), the saved filter chain,
edge cases, bad arguments (in a child process), and the README's example."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import tempfile
import textwrap
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pymeshlab
import pytest
from PIL import Image

import meshlab_featreg
from conftest import REGISTRY, REPO, load
from meshlab_featreg.api import STAGES, boundary_polylines
from meshlab_featreg.io import write_ply
from synthetic import bumpy_sphere, cube
from test_render import read_obj_polylines, read_ply_vertices

STAGE1, STAGE2, STAGE3, STAGE4 = (name for _, name in STAGES)
KIND_CODES = {"convex": 0, "concave": 1}
CURVES = {"convex": "ridges", "concave": "ravines"}


@pytest.fixture(scope="module")
def small_mesh(tmp_path_factory):
    """A registry CAD part with both kinds of features (fandisk), else a sphere with bumps and
    dents written by the test."""
    path = REGISTRY / "fandisk.off"
    if path.is_file():
        return path
    v, f = bumps_and_dents()
    path = tmp_path_factory.mktemp("mesh") / "bumps_and_dents.ply"
    write_ply(path, v, f)
    return path


def bumps_and_dents(subdivisions: int = 3):
    """A sphere with five bumps (convex features) between whose feet lie concave creases."""
    return bumpy_sphere(5, subdivisions=subdivisions)


def expected_kind(mesh, kind: str, params: dict):
    """The four stages applied here one by one on a fresh MeshSet: weights, raw and smooth
    region ids, boundary and curve layers (points and edges), curve ids."""
    ms = load(mesh) if not isinstance(mesh, tuple) else _arrays_meshset(*mesh)
    ms.current_mesh().compact()
    by_stage = {
        name: {p: v for p, v in params.items() if p in ms.filter_parameter_values(name)}
        for name in (STAGE1, STAGE2, STAGE3, STAGE4)
    }
    ms.apply_filter(STAGE1, feature_kind=KIND_CODES[kind], **by_stage[STAGE1])
    m = ms.current_mesh()
    out = {"weights": m.vertex_scalar_array().copy()}
    ms.apply_filter(STAGE2, **by_stage[STAGE2])
    out["raw"] = m.vertex_custom_scalar_attribute_array("featreg_raw_region").copy()
    ms.apply_filter(STAGE3, **by_stage[STAGE3])
    out["smooth"] = m.vertex_custom_scalar_attribute_array("featreg_smooth_region").copy()
    out["boundaries"] = boundary_polylines(ms.mesh(1))
    ms.apply_filter(STAGE4, **by_stage[STAGE4])
    out["curve_ids"] = m.vertex_custom_scalar_attribute_array("featreg_curve").copy()
    out["curves"] = boundary_polylines(ms.mesh(2))
    return out


def _arrays_meshset(v, f):
    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(v, f))
    return ms


def assert_same_polylines(got: list[np.ndarray], expected) -> None:
    assert len(got) == len(expected)
    for g, e in zip(got, expected):
        points = np.vstack([e.points, e.points[:1]]) if e.closed else e.points
        assert g.shape == points.shape and np.array_equal(g, points)


# ------------------------------------------------------------------------------ the results


PARAMS = dict(threshold=0.45, alpha=0.3, omega=0.8, min_spur_length=2.0, percentile=90.0)


def test_extract_gives_what_the_four_filters_give(small_mesh):
    r = meshlab_featreg.extract(small_mesh, **PARAMS)
    assert r.kinds == ("convex", "concave") and r.name == small_mesh.stem
    n = len(r.vertices)
    assert r.faces.shape[1] == 3 and r.faces.max() < n
    for kind in r.kinds:
        e = expected_kind(small_mesh, kind, PARAMS)
        assert np.array_equal(r.weights[kind], e["weights"])
        assert r.raw_regions[kind].dtype.kind == "i" and r.raw_regions[kind].shape == (n,)
        assert np.array_equal(r.raw_regions[kind], e["raw"])
        assert np.array_equal(r.regions[kind], e["smooth"])
        assert np.array_equal(r.curve_ids[kind], e["curve_ids"])
        assert (r.regions[kind] >= 0).any() and r.regions[kind].min() == -1
        assert_same_polylines(r.boundaries[kind], e["boundaries"])
        assert r.boundary_regions[kind] == [b.region for b in e["boundaries"]]
        assert_same_polylines(r.curves[kind], e["curves"])
        assert all(c.ndim == 2 and c.shape[1] == 3 for c in r.curves[kind])
        # The stage filters' own figures agree with the arrays.
        counts = r.counts()[kind]
        assert counts["regions"] == r.stats[kind]["smooth_regions"]["regions"]
        assert counts["curves"] == r.stats[kind]["curves"]["curves"]
    assert r.params["threshold"] == 0.45 and r.params["alpha"] == 0.3
    assert r.params["lambda1"] == 1.0 and r.params["max_iterations"] == 10000


def test_timings_per_stage_and_kind(small_mesh):
    r = meshlab_featreg.extract(small_mesh)
    assert list(r.timings) == ["weights", "raw_regions", "smooth_regions", "curves"]
    assert all(t > 0 for t in r.timings.values())
    for stage, total in r.timings.items():
        assert total == pytest.approx(sum(r.kind_timings[k][stage] for k in r.kinds))


def test_meshset_input_is_copied_and_left_unchanged(small_mesh):
    ms = load(small_mesh)
    ms.meshing_surface_subdivision_midpoint(iterations=1)  # the current mesh, not the file
    n = ms.current_mesh().vertex_number()
    r = meshlab_featreg.extract(ms, kinds=["concave"])
    assert r.kinds == ("concave",) and len(r.vertices) == n
    m = ms.current_mesh()
    assert ms.mesh_number() == 1 and not m.has_vertex_scalar()
    assert not m.vertex_selection_array().any()
    # No custom attribute (the PLY writer offers one flag per custom attribute of the mesh).
    assert not [k for k in ms.filter_parameter_values("ply") if k.startswith("__ca_")]
    # The same as the subdivided mesh from a file.
    path = os.path.join(tempfile.mkdtemp(), "subdivided.ply")
    ms.save_current_mesh(path)
    r2 = meshlab_featreg.extract(path, kinds="concave")
    assert np.array_equal(r.regions["concave"], r2.regions["concave"])


def test_array_input_keeps_the_callers_vertex_order():
    v, f = bumps_and_dents(subdivisions=5)
    perm = np.random.default_rng(1).permutation(len(v))
    inverse = np.argsort(perm)
    r = meshlab_featreg.extract((v[perm], inverse[f]), kinds=("convex",))
    ref = meshlab_featreg.extract((v, f), kinds=("convex",))
    assert np.array_equal(r.vertices, v[perm])
    assert np.allclose(r.weights["convex"], ref.weights["convex"][perm], atol=1e-12)
    inside = ref.raw_regions["convex"] >= 0
    assert inside.any() and np.array_equal(r.raw_regions["convex"] >= 0, inside[perm])
    e = expected_kind((v, f), "convex", {})
    assert np.array_equal(ref.regions["convex"], e["smooth"])


def test_preset_gives_table_2_and_explicit_parameters_win(small_mesh):
    r = meshlab_featreg.extract(small_mesh, kinds="convex", preset="venus", alpha=0.1)
    table = meshlab_featreg.PRESETS["venus"]
    assert r.preset == "venus"
    for name, value in table.items():
        assert r.params[name] == (0.1 if name == "alpha" else value)
    # The filters got those values: they are in the saved chain.
    xml = ET.fromstring(r.script)
    values = {
        p.get("name"): float(p.get("value"))
        for f in xml.iter("filter")
        for p in f.iter("Param")
        if p.get("type") == "RichFloat"
    }
    assert values["threshold"] == pytest.approx(0.6) and values["nu"] == pytest.approx(4.5)
    assert values["alpha"] == pytest.approx(0.1)
    # And they matter: the defaults select more (T = 0.4 instead of 0.6).
    d = meshlab_featreg.extract(small_mesh, kinds="convex")
    assert (d.raw_regions["convex"] >= 0).sum() > (r.raw_regions["convex"] >= 0).sum()
    # "custom" and None: the filters' defaults.
    c = meshlab_featreg.extract(small_mesh, kinds="convex", preset="custom")
    assert c.params == d.params and c.preset is None


def test_a_kind_without_features_skips_its_later_stages(mesh_file):
    box = mesh_file(*cube(8), name="box")  # convex edges only
    r = meshlab_featreg.extract(box)
    assert np.all(r.weights["concave"] == 0)
    assert np.all(r.raw_regions["concave"] == -1) and np.all(r.regions["concave"] == -1)
    assert r.boundaries["concave"] == [] and r.curves["concave"] == []
    assert r.stats["concave"]["weights"] is not None
    assert all(r.stats["concave"][s] is None for s in ("raw_regions", "smooth_regions", "curves"))
    assert r.kind_timings["concave"]["smooth_regions"] == 0.0
    assert (r.regions["convex"] >= 0).any() and r.curves["convex"]
    # No region at all (T above every weight): stages 3 and 4 do not run.
    none = meshlab_featreg.extract(box, kinds="convex", threshold=2.0)
    assert none.stats["convex"]["raw_regions"]["regions"] == 0
    assert none.stats["convex"]["smooth_regions"] is None and none.counts()["convex"]["regions"] == 0


# ------------------------------------------------------------------------------- save, script


def test_save_writes_ply_obj_and_json(small_mesh, tmp_path):
    r = meshlab_featreg.extract(small_mesh, threshold=0.5)
    paths = r.save(tmp_path / "out" / "part")
    names = sorted(p.name for p in paths)
    assert names == sorted(
        [
            "part_features.ply",
            "part_convex_boundaries.obj",
            "part_concave_boundaries.obj",
            "part_ridges.obj",
            "part_ravines.obj",
            "part_summary.json",
        ]
    )
    data = read_ply_vertices(tmp_path / "out" / "part_features.ply")
    assert np.array_equal(data["quality"], r.weights["convex"])
    for kind in r.kinds:
        assert np.array_equal(data[f"{kind}_weight"], r.weights[kind])
        assert np.array_equal(data[f"{kind}_raw_region"], r.raw_regions[kind])
        assert np.array_equal(data[f"{kind}_smooth_region"], r.regions[kind])
        assert np.array_equal(data[f"{kind}_curve"], r.curve_ids[kind])
        for what in ("raw_region", "smooth_region", "curve"):  # ids are int properties
            assert data.dtype[f"{kind}_{what}"] == np.dtype("<i4")
    assert data.dtype["convex_weight"] == np.dtype("<f8")
    assert np.array_equal(np.column_stack([data["x"], data["y"], data["z"]]), r.vertices)
    # MeshLab reads the file (vertex quality = the first kind's weight).
    ms = load(tmp_path / "out" / "part_features.ply")
    assert ms.current_mesh().face_number() == len(r.faces)
    assert ms.current_mesh().vertex_scalar_array() == pytest.approx(r.weights["convex"])
    # OBJ polylines: each boundary and curve, loops closed by their "l" line.
    for kind, file_name, lines in [(k, f"part_{k}_boundaries.obj", r.boundaries) for k in r.kinds] + [
        (k, f"part_{n}.obj", r.curves) for k, n in (("convex", "ridges"), ("concave", "ravines"))
    ]:
        points, elements = read_obj_polylines(tmp_path / "out" / file_name)
        expected = [p for p in lines[kind] if len(p) > 1]
        assert len(elements) == len(expected) > 0
        for element, polyline in zip(elements, expected):
            assert np.allclose(points[element], polyline, atol=1e-12)
    summary = json.loads((tmp_path / "out" / "part_summary.json").read_text())
    assert summary["mesh"] == small_mesh.stem and summary["vertices"] == len(r.vertices)
    assert summary["params"]["threshold"] == 0.5 and summary["kinds"] == ["convex", "concave"]
    assert summary["counts"] == r.counts()
    assert summary["timings"] == pytest.approx(r.timings)
    assert summary["stats"]["convex"]["curves"]["curves"] == len(r.curves["convex"])


def test_saved_script_replays_the_chain(small_mesh, tmp_path):
    r = meshlab_featreg.extract(small_mesh, alpha=0.3, omega=0.8)
    script = r.save_script(tmp_path / "chain.mlx")
    text = script.read_text()
    assert text.count("<filter ") == 1 and "Feature Regions: All Stages, Convex and Concave" in text
    import xml.etree.ElementTree as ET

    values = {p.get("name"): p.get("value") for p in ET.fromstring(text.split("\n", 1)[1]).iter("Param")}
    assert values["alpha"] == "0.3" and values["omega"] == "0.8" and values["feature_kinds"] == "0"
    replay = load(small_mesh)
    replay.load_filter_script(str(script))
    replay.apply_filter_script()
    m = replay.current_mesh()
    for kind in r.kinds:
        assert np.array_equal(
            m.vertex_custom_scalar_attribute_array(f"featreg_{kind}_region"), r.regions[kind]
        )
    ravines = [replay.mesh(i) for i in range(replay.mesh_number()) if "ravines" in replay.mesh(i).label()]
    assert len(ravines) == 1
    assert_same_polylines(r.curves["concave"], boundary_polylines(ravines[0]))


# ---------------------------------------------------------------------------------- render


def test_render_colours_regions_and_draws_curves(small_mesh, tmp_path):
    r = meshlab_featreg.extract(small_mesh)
    path = r.render(tmp_path / "picture.png", size=(320, 240))
    with Image.open(path) as im:
        assert im.format == "PNG" and im.size == (320, 240)
        a = np.asarray(im.convert("RGB")).astype(int)
    red = (a[..., 0] > a[..., 2] + 60) & (a[..., 0] > a[..., 1] + 60)
    blue = (a[..., 2] > a[..., 0] + 60) & (a[..., 2] > a[..., 1] + 30)
    assert red.sum() > 50 and blue.sum() > 5
    dark = a.sum(axis=2) < 200  # curves are dark red and dark blue
    assert dark.sum() > 20
    # Without the regions and curves (the concave kind only, a threshold above every weight)
    # the picture has no red at all.
    grey = meshlab_featreg.extract(small_mesh, kinds="concave", threshold=2.0)
    b = np.asarray(grey.image(size=160)).astype(int)
    assert not ((b[..., 0] > b[..., 2] + 60) & (b[..., 0] > b[..., 1] + 60)).any()
    captioned = r.image(size=200, caption=True)
    assert captioned.height > 200  # the counts below the picture


def test_render_views_and_sizes(mesh_file, tmp_path):
    r = meshlab_featreg.extract(mesh_file(*cube(2), name="box"), kinds="convex")
    front = np.asarray(r.image(view=(0, 0), size=100))
    corner = np.asarray(r.image(view={"direction": (1, 1, 1)}, size=100))
    assert not np.array_equal(front, corner)
    assert np.asarray(r.image(view=None, size=100)).shape == (100, 100, 3)


# ----------------------------------------------------------------------------- bad arguments


BAD_CALLS = {
    # expression -> the words the ValueError's message must start with / contain
    "extract(MESH, thresh=0.5)": ("thresh", "valid parameters: normalization"),
    "extract(MESH, feature_kind=1)": ("feature_kind", "kinds"),
    "extract(MESH, alpha='high')": ("alpha", "number"),
    "extract(MESH, max_iterations=2.5)": ("max_iterations", "integer"),
    "extract(MESH, omega=float('nan'))": ("omega", "finite"),
    "extract(MESH, normalization=3)": ("normalization", "one of"),
    "extract(MESH, dt=-1.0)": ("dt", "dt must be > 0"),
    # values the filters refuse: blamed on the parameter, not on the mesh
    "extract(MESH, max_iterations=0)": ("max_iterations", "iteration cap"),
    "extract(MESH, smoothing_iterations=-1)": ("smoothing_iterations", ">= 0"),
    "extract(MESH, max_iterations=2**40)": ("max_iterations", "between"),
    "extract(MESH, min_region_percent=-1.0)": ("min_region_percent", "percentages"),
    "extract(MESH, percentile=0.0)": ("percentile", "percentile"),
    "extract(MESH, kinds='ridges')": ("kinds", "convex, concave"),
    "extract(MESH, kinds=())": ("kinds", "at least one"),
    "extract(MESH, kinds=('convex', 'convex'))": ("kinds", "twice"),
    "extract(MESH, preset='david')": ("preset", "buddha_head, venus, female, male"),
    "extract(MESH, preset=3)": ("preset", "string"),
    "extract('missing.off')": ("mesh", "does not exist"),
    "extract(TMP)": ("mesh", "not a file"),
    "extract(NOT_A_MESH)": ("mesh", "cannot read"),
    "extract(POINTS)": ("mesh", "no triangles"),
    "extract(NONMANIFOLD, repair=False)": ("mesh", "non-manifold"),
    "extract(MESH, repair='yes')": ("repair", "True or False"),
    "extract(42)": ("mesh", "file path"),
    "extract(pymeshlab.MeshSet())": ("mesh", "no mesh"),
    "extract((np.zeros((3, 2)), [[0, 1, 2]]))": ("mesh", "(n, 3)"),
    "extract((np.eye(3), [[0, 1, 3]]))": ("mesh", "outside"),
    "extract((np.eye(3), [[0, 1, 2.5]]))": ("mesh", "integer"),
    "extract((np.full((3, 3), np.nan), [[0, 1, 2]]))": ("mesh", "finite"),
    "extract((np.eye(3),))": ("mesh", "pair"),
    "RESULT.render(TMP + '/x.jpg')": ("path", ".png"),
    "RESULT.render(TMP + '/x.png', size=5)": ("size", "pixels"),
    "RESULT.render(TMP + '/x.png', size='big')": ("size", "pixels"),
    "RESULT.render(TMP + '/x.png', view=(0, 0, 0))": ("view", ""),
    "RESULT.render(TMP + '/x.png', shading='toon')": ("shading", ""),
    "RESULT.save('')": ("path_prefix", ""),
}


def test_bad_arguments_raise_value_errors_naming_them(small_mesh, mesh_file, tmp_path):
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    f = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3], [0, 1, 2]])  # edge (0, 1): 3 faces
    not_a_mesh = tmp_path / "garbage.off"
    not_a_mesh.write_text("OFF\n3 1 0\n0 0 0\n")
    # One child process for all cases: a crash in a filter fails this test, not the run.
    code = textwrap.dedent(f"""
        import json, numpy as np, pymeshlab
        from meshlab_featreg import extract
        MESH, TMP = {str(small_mesh)!r}, {str(tmp_path)!r}
        NOT_A_MESH, POINTS = {str(not_a_mesh)!r}, {str(mesh_file(v, None, name="points"))!r}
        NONMANIFOLD = {str(mesh_file(v, f, name="nonmanifold"))!r}
        RESULT = extract(MESH, kinds="convex")
        out = {{}}
        for expression in {list(BAD_CALLS)!r}:
            try:
                eval(expression)
                out[expression] = None
            except (ValueError, TypeError) as e:  # TypeError for a mesh of the wrong type
                out[expression] = str(e)
        print(json.dumps(out))
    """)
    p = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=300, cwd=tmp_path
    )
    assert p.returncode == 0, p.stderr[-3000:]
    messages = json.loads(p.stdout.strip().splitlines()[-1])
    for expression, (argument, words) in BAD_CALLS.items():
        message = messages[expression]
        assert message is not None, f"{expression} raised no ValueError"
        assert message.startswith(argument), (expression, message)
        assert words in message, (expression, message)


# ------------------------------------------------------------------------------------ README


def readme_block(heading: str, language: str) -> str:
    text = (REPO / "README.md").read_text()
    section = text[text.index(heading) :]
    return re.search(rf"```{language}\n(.*?)```", section, re.S).group(1)


def test_readme_python_api_example_runs(tmp_path):
    if not (REGISTRY / "lion-head.off").is_file():
        pytest.skip("registry meshes missing: run 'make meshes'")
    code = readme_block("## Using it from the Python API", "python")
    (tmp_path / "sample_meshes").symlink_to(REPO / "sample_meshes")  # the README's paths
    p = subprocess.run(
        [sys.executable, "-P", "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=300
    )
    assert p.returncode == 0, p.stderr[-3000:]
    written = sorted(q.relative_to(tmp_path).as_posix() for q in (tmp_path / "out").rglob("*"))
    assert "out/lion-head.png" in written and "out/lion-head_features.ply" in written, written
    assert "out/lion-head_summary.json" in written
    summary = json.loads((tmp_path / "out" / "lion-head_summary.json").read_text())
    assert summary["params"]["nu"] == 4.5  # the venus preset
    assert str(summary["counts"]["convex"]["regions"]) in p.stdout


def test_a_failed_load_leaves_the_working_folder_and_later_relative_paths_work(tmp_path, monkeypatch):
    """pymeshlab moves the process into the folder of a mesh it fails to read; extract() puts it
    back, so a relative path after a broken file still works."""
    folder = tmp_path / "dir"
    folder.mkdir()
    (folder / "broken.off").write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n")  # truncated
    v, f = cube(8)
    good = folder / "good.ply"
    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(v.astype(float), f))
    ms.save_current_mesh(str(good))
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ValueError, match="^mesh: cannot read"):
        meshlab_featreg.extract("dir/broken.off")
    assert Path.cwd() == tmp_path
    r = meshlab_featreg.extract("dir/good.ply", kinds="convex")
    assert (r.regions["convex"] >= 0).any()


def test_repr_is_one_line_and_duck_typed_meshes_are_accepted():
    """repr(FeatureResult) is a one-line summary; an object with vertices and faces (as a
    trimesh.Trimesh) is a mesh."""

    class Duck:
        def __init__(self, v, f):
            self.vertices, self.faces = v, f

    v, f = cube(8)
    r = meshlab_featreg.extract(Duck(v, f), kinds="convex")
    text = repr(r)
    assert "\n" not in text and len(text) < 200 and "convex" in text and "ridges" in text
    ref = meshlab_featreg.extract((v, f), kinds="convex")
    assert np.array_equal(r.regions["convex"], ref.regions["convex"])
    with pytest.raises(TypeError, match="^mesh must be"):
        meshlab_featreg.extract(42)


def test_read_result_gives_back_what_save_wrote(small_mesh, tmp_path):
    r = meshlab_featreg.extract(small_mesh, threshold=0.5)
    r.save(tmp_path / "out" / "part")
    back = meshlab_featreg.read_result(tmp_path / "out" / "part")
    assert back.name == r.name and back.kinds == r.kinds and back.params == r.params
    assert np.array_equal(back.vertices, r.vertices) and np.array_equal(back.faces, r.faces)
    for kind in r.kinds:
        assert np.array_equal(back.weights[kind], r.weights[kind])
        for field in ("raw_regions", "regions", "curve_ids"):
            assert np.array_equal(getattr(back, field)[kind], getattr(r, field)[kind]), field
        assert back.boundary_regions[kind] == r.boundary_regions[kind]
        for got, expected in (
            (back.boundaries[kind], r.boundaries[kind]),
            (back.curves[kind], r.curves[kind]),
        ):
            assert len(got) == len(expected)
            assert all(np.array_equal(a, b) for a, b in zip(got, expected))
    assert back.counts() == r.counts()
    assert back.stats == json.loads(json.dumps(r.summary()))["stats"]
    with pytest.raises(ValueError, match="path_prefix: .*missing"):
        meshlab_featreg.read_result(tmp_path / "out" / "nothing")


def test_per_kind_results_and_the_dictionaries_built_from_them(small_mesh, tmp_path):
    """Each kind's results are one KindResult; the dictionaries by kind (result.regions["convex"]
    and the like) are read-only views of them, and read_result gives them back per kind."""
    r = meshlab_featreg.extract(small_mesh, cut_mesh=True)
    assert list(r.by_kind) == list(r.kinds) == ["convex", "concave"]
    fields = ("weights", "raw_regions", "regions", "boundaries", "boundary_regions", "curves", "curve_ids")
    for kind, k in r.by_kind.items():
        assert isinstance(k, meshlab_featreg.KindResult) and k.kind == kind
        for name in fields:
            assert getattr(r, name)[kind] is getattr(k, name), name
        assert r.stats[kind] is k.stats and r.kind_timings[kind] is k.timings
        assert r.cut_meshes[kind] is k.cut_mesh and r.counts()[kind] == k.counts()
        assert (
            repr(k) == f"<KindResult {kind}: {k.counts()['regions']} regions, {len(k.curves)} {CURVES[kind]}>"
        )
        # as Boundary objects: a loop without its repeated point, the region or curve id
        polylines = k.boundary_polylines()
        assert [b.region for b in polylines] == k.boundary_regions
        for b, p in zip(polylines, k.boundaries):
            assert np.array_equal(np.vstack([b.points, b.points[:1]]) if b.closed else b.points, p)
        assert [b.region for b in k.curve_polylines()] == list(range(len(k.curves)))
    for name in (*fields, "stats", "kind_timings", "cut_meshes"):
        with pytest.raises(AttributeError):
            setattr(r, name, {})
        with pytest.raises(TypeError):  # not lost in a dictionary built for the read
            getattr(r, name)["convex"] = None
    back = meshlab_featreg.read_result(r.save(tmp_path / "part")[0].with_name("part"))
    for kind, k in back.by_kind.items():
        assert np.array_equal(k.regions, r.by_kind[kind].regions)
        assert np.array_equal(k.cut_mesh.face_region, r.by_kind[kind].cut_mesh.face_region)
        assert k.timings == pytest.approx(r.by_kind[kind].timings)
    concave = meshlab_featreg.extract(small_mesh, kinds="concave")
    assert (
        list(concave.by_kind) == ["concave"] and concave.cut_meshes == {} and "convex" not in concave.regions
    )


@pytest.mark.parametrize("shuffled", [False, True])
def test_boundary_polylines_of_any_edge_order(shuffled):
    """Open chains first, then loops, each from its first vertex: the plugin's layout (runs of
    consecutive vertices) and any other edge order give the same polylines."""
    from meshlab_featreg.layers import boundary_polylines

    v = np.array([[i, i * i, 0.0] for i in range(7)])
    edges = np.array([[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6]], dtype=np.int32)  # a loop, a chain
    if shuffled:
        edges = edges[[2, 4, 0, 3, 5, 1]]
    lines = boundary_polylines(
        pymeshlab.Mesh(v, edge_matrix=edges, v_scalar_array=np.array([3.0] * 4 + [7.0] * 3))
    )
    assert [(len(b.points), b.closed, b.region) for b in lines] == [(3, False, 7), (4, True, 3)]
    assert np.array_equal(lines[0].points, v[4:]) and np.array_equal(lines[1].points, v[:4])
