"""The headless renderer: visibility (z-buffer), colours, polylines with depth test, framing,
the picture grid; the OBJ polyline writer; and the demo (stages 1, 2 and 3) run as a command."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pymeshlab
import pytest
from PIL import Image

from conftest import load
from meshlab_featreg import render
from meshlab_featreg.io import write_obj_polylines
from synthetic import cube, extruded_polygon, icosphere

FRONT = {"azimuth": 0.0, "elevation": 0.0}  # looking from +z towards -z, +y up
WHITE = (255, 255, 255)


def face_colored_cube(front=(0, 200, 0), other=(200, 0, 0)):
    """Unit cube centred at the origin, 4 own vertices per side so each side has one colour;
    the +z side is ``front``."""
    verts, faces, colors = [], [], []
    for axis in range(3):
        for sign in (-1.0, 1.0):
            u, w = (axis + 1) % 3, (axis + 2) % 3
            base = len(verts)
            for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                p = np.zeros(3)
                p[axis], p[u], p[w] = 0.5 * sign, 0.5 * a, 0.5 * b
                verts.append(p)
            quad = [(0, 1, 2), (0, 2, 3)] if sign > 0 else [(0, 2, 1), (0, 3, 2)]
            faces += [(base + i, base + j, base + k) for i, j, k in quad]
            colors += [front if (axis == 2 and sign > 0) else other] * 4
    return np.array(verts), np.array(faces), np.array(colors, dtype=np.uint8)


def dominant(pixel) -> int:
    return int(np.argmax(np.asarray(pixel[:3], dtype=int)))


def test_cube_from_front_shows_front_face_and_background_at_corners():
    v, f, c = face_colored_cube()
    a = np.asarray(render.render_image(v, f, c, view=FRONT, size=(120, 100))).astype(int)
    assert a.shape == (100, 120, 3)
    center = a[50, 60]
    assert dominant(center) == 1 and center[0] < 40 and center[1] > 120  # lit green, no red
    for y, x in ((0, 0), (0, 119), (99, 0), (99, 119)):
        assert tuple(a[y, x]) == WHITE
    # Seen straight on, the cube is a square: no side face shows anywhere.
    covered = np.any(a != 255, axis=2)
    assert not np.any((a[..., 0] > a[..., 1] + 30) & covered)


def test_cube_from_behind_shows_the_other_colour():
    v, f, c = face_colored_cube()
    a = np.asarray(render.render_image(v, f, c, view=(180.0, 0.0), size=(80, 80)))
    assert dominant(a[40, 40]) == 0


@pytest.mark.parametrize("near_first", [True, False])
def test_nearer_triangle_wins_whatever_the_face_order(near_first):
    # Two overlapping triangles facing +z: the red one at z = 0.5 (nearer), blue at z = -0.5.
    tri = np.array([[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [0.0, 1.0, 0.0]])
    near, far = tri + [0, 0, 0.5], tri * 1.2 + [0.1, 0, -0.5]
    v = np.vstack([near, far] if near_first else [far, near])
    f = np.array([[0, 1, 2], [3, 4, 5]])
    red, blue = (220, 0, 0), (0, 0, 220)
    c = np.array([red] * 3 + [blue] * 3 if near_first else [blue] * 3 + [red] * 3, dtype=np.uint8)
    a = np.asarray(render.render_image(v, f, c, view=FRONT, size=(100, 100), supersample=1))
    red_px = (a[..., 0] > 100) & (a[..., 2] < 30)
    blue_px = (a[..., 2] > 100) & (a[..., 0] < 30)
    assert dominant(a[55, 50]) == 0  # the middle of the near triangle
    assert red_px.sum() > 1000 and blue_px.sum() > 100  # blue only around the red triangle
    # Every pixel the near triangle covers is red: none of the far one shows through.
    s = render.make_camera(v, render.direction_from_angles(0, 0)).project(near, 100, 100, 0.04)
    fid, _, _ = render.rasterize(s, np.array([[0, 1, 2]]), 100, 100)
    assert np.all(red_px[fid >= 0])


def test_scalar_colormap_is_diverging_and_centred_at_zero():
    rgb = render.apply_colormap(np.array([-2.0, 0.0, 2.0]), "featreg", (-2.0, 2.0))
    assert dominant(rgb[0]) == 2 and dominant(rgb[2]) == 0 and rgb[1].min() > 240
    assert render.scalar_range(np.array([-0.1, 0.3, 5.0] + [0.2] * 100)) == pytest.approx(
        (-0.3, 0.3), abs=0.2
    )  # a robust, symmetric range
    v, f = icosphere(2)
    a = np.asarray(render.render_image(v, f, scalar=v[:, 0], view=FRONT, size=(100, 100)))
    assert dominant(a[50, 90]) == 0 and dominant(a[50, 10]) == 2  # +x red, -x blue
    with pytest.raises(ValueError, match="colormap"):
        render.render_image(v, f, scalar=v[:, 0], cmap="nope", size=(10, 10))


def circle(z: float, radius: float, n: int = 200) -> np.ndarray:
    t = np.linspace(0, 2 * np.pi, n)
    return np.column_stack([radius * np.cos(t), radius * np.sin(t), np.full(n, z)])


def test_polylines_on_the_visible_side_show_and_behind_the_sphere_hide():
    v, f = icosphere(4)
    r = np.sqrt(1 - 0.6**2)
    front, back = circle(0.6, r), circle(-0.6, r)  # both on the sphere, same projection
    green, magenta = (0, 255, 0), (255, 0, 255)
    common = dict(view=FRONT, size=(160, 160))
    a = np.asarray(render.render_image(v, f, polylines=[front], polyline_colors=[green], **common))
    b = np.asarray(render.render_image(v, f, polylines=[back], polyline_colors=[magenta], **common))
    plain = np.asarray(render.render_image(v, f, **common))
    is_green = (a[..., 1] > 150) & (a[..., 0] < 100) & (a[..., 2] < 100)
    assert is_green.sum() > 200  # a circle ~2 px wide, radius ~60 px
    is_magenta = (b[..., 0] > 150) & (b[..., 2] > 150) & (b[..., 1] < 100)
    assert is_magenta.sum() == 0
    assert np.abs(b.astype(int) - plain.astype(int)).max() == 0
    # The default line colour is black; a line outside the mesh is drawn too.
    c = np.asarray(render.render_image(v, f, polylines=[circle(0.0, 1.05)], **common))
    assert (c.sum(axis=2) < 60).sum() > 200


def test_png_file_has_requested_size(tmp_path):
    v, f = icosphere(1)
    out = render.render_mesh(tmp_path / "sub" / "sphere.png", v, f, size=(64, 48))
    assert out == tmp_path / "sub" / "sphere.png"
    with Image.open(out) as im:
        assert im.format == "PNG" and im.size == (64, 48) and im.mode == "RGB"


def test_automatic_view_and_framing():
    v, f = icosphere(2)
    v = v * [2.0, 0.2, 1.0] + [10, 0, 0]  # a flat disk facing +-y, off the origin
    view = render.auto_view(v, f)
    d = render.direction_from_angles(view["azimuth"], view["elevation"])
    assert abs(d[1]) > 0.7  # looks at the disk's broad side
    a = np.asarray(render.render_image(v, f, size=(100, 100)))
    covered = np.any(a != 255, axis=2)
    ys, xs = np.nonzero(covered)
    assert covered.sum() > 2000 and abs(xs.mean() - 50) < 3 and abs(ys.mean() - 50) < 3


def test_overlay_paints_its_region_with_an_exact_border_and_only_on_the_visible_side():
    v, f = icosphere(4)
    centre = v[f].mean(axis=1)
    # The upper half as a region (its own faces, on the surface), and one behind the sphere.
    top = render.Overlay(v, f[centre[:, 1] > 0], (255, 0, 0))
    hidden = render.Overlay(v, f[centre[:, 2] < -0.5], (0, 0, 255))
    a = np.asarray(render.render_image(v, f, view=FRONT, size=(160, 160), overlays=[top, hidden]))
    red = (a[..., 0] > 120) & (a[..., 1] < 60) & (a[..., 2] < 60)
    ys, xs = np.nonzero(red)
    assert red.sum() > 3000 and ys.max() <= 82  # the top half, down to the equator (y = 80)
    assert not ((a[..., 2] > 120) & (a[..., 0] < 60)).any()  # the back one is hidden
    # Overlapping overlays: the second one's "both" colour where they meet.
    left = render.Overlay(v, f[centre[:, 0] < 0], (0, 0, 255), both=(0, 255, 0))
    b = np.asarray(render.render_image(v, f, view=FRONT, size=(160, 160), overlays=[top, left]))
    green = (b[..., 1] > 120) & (b[..., 0] < 60) & (b[..., 2] < 60)
    gy, gx = np.nonzero(green)
    assert green.sum() > 1000 and gy.max() <= 82 and gx.max() <= 82


def test_automatic_view_faces_the_features():
    v, f = icosphere(3)
    centre = v[f].mean(axis=1)
    features = centre[:, 0] > 0.6  # a cap on the +x side
    view = render.auto_view(v, f, feature_faces=features)
    assert np.asarray(view["direction"]) @ np.array([1.0, 0.0, 0.0]) > 0.5


@pytest.mark.parametrize("feature_side", [(1.0, 0.2, 0.4), (0.2, -0.6, 0.8), (-0.5, 0.5, 0.7)])
def test_automatic_view_of_a_large_mesh_is_that_of_the_mesh_itself(monkeypatch, feature_side):
    """Above render._VIEW_PROXY_FACES faces the candidate views are scored on a vertex-clustered
    copy: the chosen view is the one the whole mesh gives (an ellipsoid, 327,680 faces, with
    features on a side that breaks its symmetries, so that no two candidates tie)."""
    v, f = icosphere(7)
    v = v * [1.0, 0.7, 0.5]
    centre = v[f].mean(axis=1)
    side = np.asarray(feature_side) / np.linalg.norm(feature_side)
    features = centre @ side > 0.4
    assert len(f) > render._VIEW_PROXY_FACES
    clustered = render.auto_view(v, f, feature_faces=features)
    monkeypatch.setattr(render, "_VIEW_PROXY_FACES", 10**9)
    whole = render.auto_view(v, f, feature_faces=features)
    assert np.asarray(clustered["direction"]) @ np.asarray(whole["direction"]) > 0.999


def test_tight_fit_fills_the_picture():
    v, f, c = face_colored_cube()
    v = v + [3.0, -1.0, 0.0]
    sphere = np.asarray(render.render_image(v, f, c, view=FRONT, size=(100, 100), margin=0.0))
    tight = np.asarray(render.render_image(v, f, c, view=FRONT, size=(100, 100), margin=0.0, fit="tight"))
    # The square side of a cube fills sqrt(1/3) of the bounding sphere's diameter, or all.
    side = np.sqrt(np.any(sphere != 255, axis=2).sum())
    assert side == pytest.approx(100 / np.sqrt(3), abs=2)
    assert np.any(tight != 255, axis=2).sum() >= 98 * 98


def test_render_grid_tiles_pictures_with_labels(tmp_path):
    red = Image.new("RGB", (50, 40), (255, 0, 0))
    path = tmp_path / "blue.png"
    Image.new("RGB", (30, 40), (0, 0, 255)).save(path)
    out = render.render_grid(
        tmp_path / "grid.png", [red, path, red], columns=2, labels=["a", "b\nsecond line"], title="title"
    )
    with Image.open(out) as im:
        w, h = im.size
        a = np.asarray(im.convert("RGB"))
    assert w >= 2 * 50 and h >= 2 * 40
    assert np.count_nonzero(np.all(a == (255, 0, 0), axis=2)) == 2 * 50 * 40
    assert np.count_nonzero(np.all(a == (0, 0, 255), axis=2)) == 30 * 40
    with pytest.raises(ValueError):
        render.render_grid(tmp_path / "x.png", [red], columns=1, labels=["a", "b"])


def test_stacked_pictures_and_a_quantized_png(tmp_path):
    red = Image.new("RGB", (50, 40), (255, 0, 0))
    path = tmp_path / "blue.png"
    Image.new("RGB", (30, 20), (0, 0, 255)).save(path)
    out = render.stack_pictures(tmp_path / "sub" / "stack.png", [red, path])
    with Image.open(out) as im:
        a = np.asarray(im.convert("RGB"))
    assert a.shape == (60, 50, 3) and np.all(a[:40] == (255, 0, 0))
    assert np.all(a[40:, 10:40] == (0, 0, 255)) and np.all(a[40:, :10] == 255)  # centred on white
    with pytest.raises(ValueError):
        render.stack_pictures(tmp_path / "none.png", [])
    v, f = icosphere(2)
    shaded = render.render_mesh(tmp_path / "shaded.png", v, f, scalar=v[:, 0], size=(80, 60))
    before = np.asarray(Image.open(shaded).convert("RGB"), dtype=int)
    assert render.quantize_png(shaded, colors=16) == shaded
    with Image.open(shaded) as im:
        assert im.mode == "P" and im.size == (80, 60)
        after = np.asarray(im.convert("RGB"), dtype=int)
    assert len(np.unique(after.reshape(-1, 3), axis=0)) <= 16 and np.abs(after - before).mean() < 8


def test_region_colors_paint_each_kind_and_their_overlap():
    from meshlab_featreg import palette

    convex = np.array([True, True, False, False])
    concave = np.array([False, True, True, False])
    rgb = palette.region_colors(convex, concave)
    expected = [palette.REGION["convex"], palette.BOTH, palette.REGION["concave"], palette.SURFACE]
    assert rgb.dtype == np.uint8 and rgb.tolist() == [list(c) for c in expected]
    own = palette.region_colors(
        convex, concave, (1, 2, 3), {"convex": (4, 5, 6), "concave": (7, 8, 9)}, (0, 0, 0)
    )
    assert own.tolist() == [[4, 5, 6], [0, 0, 0], [7, 8, 9], [1, 2, 3]]


def test_invalid_input_is_rejected():
    v, f = icosphere(1)
    with pytest.raises(ValueError):
        render.render_image(v, f + len(v), size=(10, 10))
    with pytest.raises(ValueError):
        render.render_image(v, f, scalar=np.zeros(3), size=(10, 10))
    with pytest.raises(ValueError):
        render.render_image(v[:, :2], f, size=(10, 10))


def read_ply_vertices(path) -> np.ndarray:
    """The vertex records of a binary little-endian PLY with scalar vertex properties."""
    raw = path.read_bytes()
    head, body = raw.split(b"end_header\n", 1)
    types = {"double": "<f8", "float": "<f4", "uchar": "u1", "int": "<i4"}
    fields, count, in_vertex = [], 0, False
    for line in head.decode("ascii").splitlines():
        words = line.split()
        if words[:2] == ["element", "vertex"]:
            count, in_vertex = int(words[2]), True
        elif words[:1] == ["element"]:
            in_vertex = False
        elif in_vertex and words[:1] == ["property"]:
            fields.append((words[2], types[words[1]]))
    return np.frombuffer(body, dtype=np.dtype(fields), count=count)


def run_demo(tmp_path, *args):
    # cwd outside the repository: the source folder would shadow the installed package.
    return subprocess.run(
        [sys.executable, "-m", "meshlab_featreg.demo", *args],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=120,
    )


def read_obj_polylines(path) -> tuple[np.ndarray, list[list[int]]]:
    """The ``v`` points and the polylines (0-based index lists) of an OBJ file: consecutive
    ``l`` lines that share an end are chained into one polyline."""
    points, lines = [], []
    for line in path.read_text().splitlines():
        words = line.split()
        if words[:1] == ["v"]:
            points.append([float(x) for x in words[1:4]])
        elif words[:1] == ["l"]:
            index = [int(i) - 1 for i in words[1:]]
            closed = bool(lines) and lines[-1][0] == lines[-1][-1] and len(lines[-1]) > 2
            if lines and lines[-1][-1] == index[0] and not closed:
                lines[-1] += index[1:]
            else:
                lines.append(index)
    return np.array(points).reshape(-1, 3), lines


def test_obj_polylines_close_loops_and_skip_single_points(tmp_path):
    square = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    chain = np.array([[0.0, 0, 1], [0.5, 0, 1], [1, 0.25, 1]])
    path = tmp_path / "lines.obj"
    write_obj_polylines(path, [square, chain, np.array([[2.0, 2, 2]])], [True, False, True])
    points, lines = read_obj_polylines(path)
    assert np.array_equal(points, np.vstack([square, chain, [[2.0, 2, 2]]]))
    assert lines == [[0, 1, 2, 3, 0], [4, 5, 6]]
    # One segment per "l" line: MeshLab's reader (pymeshlab's) reads every edge back.
    assert all(len(line.split()) == 3 for line in path.read_text().splitlines() if line.startswith("l "))
    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(str(path))
    assert ms.current_mesh().edge_number() == 4 + 2
    write_obj_polylines(path, [], [])
    assert read_obj_polylines(path)[0].shape == (0, 3)
    with pytest.raises(ValueError):
        write_obj_polylines(path, [square], [True, False])
    with pytest.raises(ValueError):
        write_obj_polylines(path, [square[:, :2]], [True])


def expected_stages(mesh, kind: int):
    """Stages 1, 2 and 3 with default parameters for one kind, applied here: weights, raw and
    smooth region ids, and the boundary layer."""
    ms = load(mesh)
    ms.current_mesh().compact()
    ms.compute_scalar_feature_weights_by_hinge_angle(feature_kind=kind)
    weights = ms.current_mesh().vertex_scalar_array().copy()
    ms.compute_selection_raw_feature_regions()
    m = ms.current_mesh()
    raw = m.vertex_custom_scalar_attribute_array("featreg_raw_region").copy()
    ms.compute_selection_smooth_feature_regions()
    smooth = ms.current_mesh().vertex_custom_scalar_attribute_array("featreg_smooth_region").copy()
    layer = ms.mesh(ms.mesh_number() - 1)
    return weights, raw, smooth, layer.vertex_matrix().copy(), layer.edge_number(), ms


def test_demo_writes_ply_obj_and_png_of_all_four_stages(tmp_path, mesh_file):
    mesh = mesh_file(*extruded_polygon("cross", cell=12), name="cross").resolve()  # both kinds
    p = run_demo(tmp_path, "--out", "out", "--mesh", str(mesh))
    assert p.returncode == 0, p.stderr
    out = tmp_path / "out"
    ply = out / f"{mesh.stem}_features.ply"
    png = out / f"{mesh.stem}_features.png"
    objs = {kind: out / f"{mesh.stem}_{kind}_boundaries.obj" for kind in ("convex", "concave")}
    curve_objs = {
        kind: out / f"{mesh.stem}_{name}.obj" for kind, name in (("convex", "ridges"), ("concave", "ravines"))
    }
    for path in (ply, png, *objs.values(), *curve_objs.values()):
        assert path.is_file() and path.name in p.stdout
    summary = [line for line in p.stdout.splitlines() if line.startswith(("convex:", "concave:"))]
    assert len(summary) == 2 and all("raw region" in s and "J " in s for s in summary)

    data = read_ply_vertices(ply)
    names = {
        f"{kind}_{what}"
        for kind in ("convex", "concave")
        for what in ("weight", "raw_region", "smooth_region", "curve")
    }
    assert names | {"quality"} <= set(data.dtype.names)
    assert np.array_equal(data["quality"], data["convex_weight"])
    for code, kind in ((0, "convex"), (1, "concave")):
        weights, raw, smooth, layer_points, layer_edges, _ms = expected_stages(mesh, code)
        assert data[f"{kind}_weight"] == pytest.approx(weights, abs=1e-12)
        assert np.array_equal(data[f"{kind}_raw_region"], raw)
        assert np.array_equal(data[f"{kind}_smooth_region"], smooth)
        assert (raw >= 0).any() and (smooth >= 0).any()  # the test mesh has both kinds
        points, lines = read_obj_polylines(objs[kind])
        assert len(lines) > 0
        assert points == pytest.approx(layer_points, abs=1e-12)  # the layer's points, in order
        # One "l" line per segment, chained back into polylines that hold every edge of the layer.
        assert sum(len(line) - 1 for line in lines) == layer_edges
        assert all(0 <= i < len(points) for line in lines for i in line)
        # Stage 4: the skeleton vertices carry curve ids, inside the smooth regions.
        curve = data[f"{kind}_curve"]
        assert (curve >= 0).any() and ((curve < 0) | (smooth >= 0)).all()
        points, lines = read_obj_polylines(curve_objs[kind])
        assert len(points) > 0
    with Image.open(png) as im:
        assert im.format == "PNG" and min(im.size) > 1000  # a 2 x 2 grid of 600-pixel pictures


def test_demo_copes_with_a_mesh_without_concave_features(tmp_path, mesh_file):
    mesh = mesh_file(*cube(2), name="box").resolve()  # convex edges only: concave weights all 0
    p = run_demo(tmp_path, "--out", "out", "--mesh", str(mesh))
    assert p.returncode == 0, p.stderr
    data = read_ply_vertices(tmp_path / "out" / f"{mesh.stem}_features.ply")
    assert np.all(data["concave_weight"] == 0) and np.all(data["concave_smooth_region"] == -1)
    assert (data["convex_raw_region"] >= 0).any()
    points, lines = read_obj_polylines(tmp_path / "out" / f"{mesh.stem}_concave_boundaries.obj")
    assert len(points) == 0 and lines == []
    assert "concave: 0 raw regions" in p.stdout


def test_demo_reports_errors_in_one_line(tmp_path):
    p = run_demo(tmp_path, "--out", "out", "--mesh", str(tmp_path / "missing.off"))
    assert p.returncode == 1
    assert "missing.off" in p.stderr and len(p.stderr.strip().splitlines()) == 1
    assert "Traceback" not in p.stderr
    h = run_demo(tmp_path, "--help")
    assert h.returncode == 0 and "--mesh" in h.stdout
