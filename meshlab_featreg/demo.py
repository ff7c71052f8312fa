"""Demo of the whole pipeline on a sample mesh: feature weights (stage 1), raw feature regions
(stage 2), smooth feature regions with their boundary curves (stage 3) and feature curves
(stage 4: ridges of the convex regions, ravines of the concave ones).

Run ``python -m meshlab_featreg.demo --out DIR [--mesh FILE]``. It writes

- ``DIR/<name>_features.ply``: the mesh with the vertex properties ``convex_weight``,
  ``concave_weight`` (stage 1, default normalization), ``convex_raw_region``,
  ``concave_raw_region`` (stage 2, region id or -1), ``convex_smooth_region``,
  ``concave_smooth_region`` (stage 3, region id or -1), ``convex_curve``, ``concave_curve``
  (stage 4, curve id of the skeleton vertices or -1) and ``quality`` = ``convex_weight``;
- ``DIR/<name>_convex_boundaries.obj`` and ``DIR/<name>_concave_boundaries.obj``: the smooth
  region boundaries as polylines (OBJ ``v`` and ``l`` lines);
- ``DIR/<name>_ridges.obj`` and ``DIR/<name>_ravines.obj``: the feature curves, likewise;
- ``DIR/<name>_features.png``: both weights, the smooth regions with their boundaries, and the
  feature curves.

All stages run with their default parameters. The helpers :func:`smooth_feature_regions` and
:func:`boundary_polylines` read what stage 3 writes (the selection, the region attribute and the
boundary layer) and are used by the scripts that render the documentation figures as well.
"""
from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, NoReturn, Sequence

import numpy as np

if TYPE_CHECKING:
    import pymeshlab

DEFAULT_MESH = Path("sample_meshes") / "registry" / "lion-head.off"
KINDS = (("convex", 0), ("concave", 1))

GREY = (205, 205, 210)
RED = (225, 60, 50)
BLUE = (55, 105, 225)
PURPLE = (155, 60, 180)
DARK = {"convex": (110, 0, 0), "concave": (0, 15, 100)}
CURVE_NAMES = {"convex": "ridges", "concave": "ravines"}  # stage 4's curves of each kind


class _Parser(argparse.ArgumentParser):
    """Argument errors as one line and exit status 1."""

    def error(self, message: str) -> NoReturn:
        self.exit(1, f"{self.prog}: error: {message}\n")


@dataclass
class Boundary:
    """One boundary curve of a smooth region: its points in order (each on a mesh edge), whether
    it is a closed loop (else an open chain ending on the mesh border) and the region's id."""

    points: np.ndarray
    closed: bool
    region: int


@dataclass
class SmoothResult:
    """What stage 3 wrote: the smooth region of each vertex (-1 outside), the boundary curves and
    the values the filter returned."""

    region: np.ndarray
    boundaries: list[Boundary]
    stats: dict[str, object]


@dataclass
class CurveResult:
    """What stage 4 wrote: the curve id of each vertex (-1 off the skeleton), the smoothed
    curves (ridges for convex regions, ravines for concave ones) and the returned values."""

    curve: np.ndarray
    curves: list[Boundary]
    stats: dict[str, object]


@dataclass
class KindResult:
    """The four stages of one feature kind."""

    weights: np.ndarray       # stage 1 weight per vertex
    raw_region: np.ndarray    # stage 2 region id per vertex, -1 outside
    raw_stats: dict[str, object]
    smooth: SmoothResult
    curves: CurveResult

    @property
    def raw_regions(self) -> int:
        return int(self.raw_stats.get("regions", 0))

    @property
    def smooth_regions(self) -> int:
        return int(self.smooth.stats.get("regions", 0))


@dataclass
class DemoResult:
    """All stages of both kinds on one mesh."""

    name: str
    vertices: np.ndarray
    faces: np.ndarray
    kinds: dict[str, KindResult] = field(default_factory=dict)


def default_mesh() -> Path:
    """The repository's lion-head when it can be found (above the current folder or above this
    package, for a package installed in the repository's virtual environment), else
    pymeshlab's own bunny sample."""
    for base in (Path.cwd(), *Path.cwd().parents, *Path(__file__).resolve().parents):
        candidate = base / DEFAULT_MESH
        if candidate.is_file():
            return candidate
    import pymeshlab

    bunny = Path(pymeshlab.__file__).parent / "tests" / "sample_meshes" / "bunny.obj"
    if bunny.is_file():
        return bunny
    raise FileNotFoundError(f"no sample mesh found ({DEFAULT_MESH} or {bunny}); pass --mesh FILE")


def boundary_polylines(layer: "pymeshlab.Mesh") -> list[Boundary]:
    """The polylines of a stage 3 boundary layer (an edge mesh: one vertex per contour point,
    one edge per consecutive pair, region id in vertex quality), in the layer's order.

    Each polyline follows the edges from a point with no predecessor (an open chain) or from the
    first point of a loop not yet visited (a closed loop); a point without edges is a polyline
    of one point."""
    n = layer.vertex_number()
    if n == 0:
        return []
    points = np.asarray(layer.vertex_matrix(), dtype=float)
    quality = np.asarray(layer.vertex_scalar_array(), dtype=float) if layer.has_vertex_scalar() \
        else np.full(n, -1.0)
    edges = np.asarray(layer.edge_matrix(), dtype=np.int64).reshape(-1, 2) \
        if layer.edge_number() else np.zeros((0, 2), dtype=np.int64)
    succ = np.full(n, -1, dtype=np.int64)
    pred = np.full(n, -1, dtype=np.int64)
    for a, b in edges:
        if a != b and succ[a] < 0 and pred[b] < 0:
            succ[a], pred[b] = b, a
    seen = np.zeros(n, dtype=bool)
    out: list[Boundary] = []
    starts = np.concatenate([np.flatnonzero(pred < 0), np.arange(n)])
    for s in starts:
        if seen[s]:
            continue
        chain = [int(s)]
        seen[s] = True
        while succ[chain[-1]] >= 0 and not seen[succ[chain[-1]]]:
            chain.append(int(succ[chain[-1]]))
            seen[chain[-1]] = True
        closed = len(chain) > 1 and succ[chain[-1]] == s
        out.append(Boundary(points[chain], bool(closed), int(round(quality[s]))))
    return out


def smooth_feature_regions(ms: "pymeshlab.MeshSet", **params: float) -> SmoothResult:
    """Apply stage 3 to the current mesh of ``ms`` (its vertex selection = the raw regions) with
    ``params`` (defaults for the others) and read the result: the smooth region of each vertex,
    the boundary polylines of the new layer and the returned values. The current mesh stays the
    source mesh; the boundary layer stays in ``ms``.

    An empty selection has nothing to smooth (the filter refuses it): the result then has no
    region and no boundary."""
    m = ms.current_mesh()
    if not np.any(m.vertex_selection_array()):
        return SmoothResult(np.full(m.vertex_number(), -1, dtype=np.int64), [],
                            {"regions": 0, "loops": 0, "energy_before": 0.0, "energy_after": 0.0,
                             "internal_before": 0.0, "internal_after": 0.0,
                             "external_after": 0.0, "removed": 0, "added": 0, "rounds": 0,
                             "converged": True})
    source = ms.current_mesh_id()
    stats = dict(ms.compute_selection_smooth_feature_regions(**params) or {})
    layer = ms.mesh(ms.mesh_number() - 1)
    boundaries = boundary_polylines(layer)
    ms.set_current_mesh(source)
    m = ms.current_mesh()
    region = np.rint(m.vertex_custom_scalar_attribute_array("featreg_smooth_region"))
    return SmoothResult(region.astype(np.int64), boundaries, stats)


def feature_curves(ms: "pymeshlab.MeshSet") -> CurveResult:
    """Apply stage 4 to the current mesh of ``ms`` (its vertex selection = the regions) with
    default parameters and read the result; nothing selected gives no curve."""
    m = ms.current_mesh()
    if not np.any(m.vertex_selection_array()):
        return CurveResult(np.full(m.vertex_number(), -1, dtype=np.int64), [],
                           {"curves": 0, "junctions": 0, "total_length": 0.0})
    source = ms.current_mesh_id()
    stats = dict(ms.generate_feature_curves_by_skeleton() or {})
    curves = boundary_polylines(ms.mesh(ms.mesh_number() - 1))  # the same layer format
    ms.set_current_mesh(source)
    curve = np.rint(ms.current_mesh().vertex_custom_scalar_attribute_array("featreg_curve"))
    return CurveResult(curve.astype(np.int64), curves, stats)


def run_pipeline(mesh: Path) -> DemoResult:
    """Load ``mesh`` and run the four stages with default parameters for both kinds."""
    import pymeshlab

    import meshlab_featreg

    meshlab_featreg.load()
    if not mesh.is_file():
        raise FileNotFoundError(f"mesh file {mesh} does not exist")
    ms = pymeshlab.MeshSet()
    try:
        ms.load_new_mesh(str(mesh))
    except pymeshlab.PyMeshLabException as e:
        raise ValueError(f"cannot read {mesh}: {e}") from None
    m = ms.current_mesh()
    m.compact()
    if m.vertex_number() == 0 or m.face_number() == 0:
        raise ValueError(f"{mesh} has no triangles")
    result = DemoResult(mesh.stem, np.array(m.vertex_matrix()), np.array(m.face_matrix()))
    for kind, code in KINDS:
        ms.compute_scalar_feature_weights_by_hinge_angle(feature_kind=code)
        weights = np.array(ms.current_mesh().vertex_scalar_array(), dtype=float)
        if np.ptp(weights) == 0:  # e.g. no concave edge at all: stage 2 has nothing to separate
            ms.set_selection_none()
            raw_stats: dict[str, object] = {"regions": 0}
            raw = np.full(len(weights), -1.0)
        else:
            raw_stats = dict(ms.compute_selection_raw_feature_regions() or {})
            raw = np.rint(ms.current_mesh().vertex_custom_scalar_attribute_array(
                "featreg_raw_region"))
        smooth = smooth_feature_regions(ms)
        curves = feature_curves(ms)
        result.kinds[kind] = KindResult(weights, raw.astype(np.int64), raw_stats, smooth, curves)
    return result


def region_colors(convex: np.ndarray, concave: np.ndarray) -> np.ndarray:
    """Per-vertex RGB: red in a convex region, blue in a concave one, purple in both, grey
    elsewhere."""
    rgb = np.tile(np.array(GREY, dtype=np.uint8), (len(convex), 1))
    rgb[convex & ~concave] = RED
    rgb[concave & ~convex] = BLUE
    rgb[convex & concave] = PURPLE
    return rgb


def write_outputs(result: DemoResult, out: Path, size: int = 600) -> list[Path]:
    """Write the PLY, the two OBJ files and the PNG of :func:`run_pipeline`'s result into
    ``out``; return their paths."""
    from .io import write_obj_polylines, write_ply
    from .render import auto_view, render_grid, render_image

    out.mkdir(parents=True, exist_ok=True)
    k = result.kinds
    properties = {"quality": k["convex"].weights}
    for kind, _ in KINDS:
        properties[f"{kind}_weight"] = k[kind].weights
    for stage in ("raw", "smooth"):
        for kind, _ in KINDS:
            region = k[kind].raw_region if stage == "raw" else k[kind].smooth.region
            properties[f"{kind}_{stage}_region"] = region.astype(float)
    for kind, _ in KINDS:
        properties[f"{kind}_curve"] = k[kind].curves.curve.astype(float)
    ply = out / f"{result.name}_features.ply"
    write_ply(ply, result.vertices, result.faces, properties)
    paths = [ply]
    for kind, _ in KINDS:
        obj = out / f"{result.name}_{kind}_boundaries.obj"
        b = k[kind].smooth.boundaries
        write_obj_polylines(obj, [x.points for x in b], [x.closed for x in b])
        paths.append(obj)
    for kind, _ in KINDS:
        obj = out / f"{result.name}_{CURVE_NAMES[kind]}.obj"
        c = k[kind].curves.curves
        write_obj_polylines(obj, [x.points for x in c], [x.closed for x in c])
        paths.append(obj)

    view = auto_view(result.vertices, result.faces)
    common = dict(view=view, size=(size, size), fit="tight")
    pictures = [render_image(result.vertices, result.faces, scalar=k[kind].weights,
                             value_range=(-1.0, 1.0), colorbar=True, **common)
                for kind, _ in KINDS]
    lines = [(b.points, DARK[kind]) for kind, _ in KINDS for b in k[kind].smooth.boundaries]
    colors = region_colors(k["convex"].smooth.region >= 0, k["concave"].smooth.region >= 0)
    pictures.append(render_image(result.vertices, result.faces, colors,
                                 polylines=[p for p, _ in lines],
                                 polyline_colors=[c for _, c in lines], line_width=1.5,
                                 **common))
    curve_lines = [(c.points, DARK[kind]) for kind, _ in KINDS for c in k[kind].curves.curves]
    pictures.append(render_image(result.vertices, result.faces, colors,
                                 polylines=[p for p, _ in curve_lines],
                                 polyline_colors=[c for _, c in curve_lines], line_width=2.0,
                                 **common))
    labels = [f"{result.name}: {kind} weight (stage 1)" for kind, _ in KINDS]
    labels.append(f"smooth regions (stage 3) and their boundaries:\n"
                  f"{k['convex'].smooth_regions} convex (red), "
                  f"{k['concave'].smooth_regions} concave (blue)")
    labels.append(f"feature curves (stage 4):\n{k['convex'].curves.stats['curves']} ridges (red), "
                  f"{k['concave'].curves.stats['curves']} ravines (blue)")
    png = render_grid(out / f"{result.name}_features.png", pictures, columns=2, labels=labels)
    paths.append(png)
    return paths


def summary(result: DemoResult) -> list[str]:
    """A line on the mesh, then one line per kind: regions raw / smooth, selected vertices and
    the stage 3 energy J before and after."""
    def count(n: int, word: str, plural: str | None = None) -> str:
        return f"{n} {word if n == 1 else plural or word + 's'}"

    lines = [f"{result.name}: {len(result.vertices)} vertices, {len(result.faces)} faces"]
    for kind, r in result.kinds.items():
        s = r.smooth.stats
        lines.append(
            f"{kind}: {count(r.raw_regions, 'raw region')} "
            f"({count(int(np.count_nonzero(r.raw_region >= 0)), 'vertex', 'vertices')})"
            f" -> {r.smooth_regions} smooth "
            f"({count(int(np.count_nonzero(r.smooth.region >= 0)), 'vertex', 'vertices')}, "
            f"{count(len(r.smooth.boundaries), 'boundary curve')}); "
            f"J {float(s['energy_before']):.4g} -> {float(s['energy_after']):.4g}; "
            f"{count(int(r.curves.stats['curves']), CURVE_NAMES[kind][:-1])}")
    return lines


def main(argv: Sequence[str] | None = None) -> int:
    parser = _Parser(prog="python -m meshlab_featreg.demo",
                     description="Run the four stages (feature weights, raw feature regions, "
                                 "smooth feature regions, feature curves) for convex and concave "
                                 "features of a mesh; write a PLY file, the boundaries and curves "
                                 "as OBJ files and a PNG picture.")
    parser.add_argument("--out", required=True, type=Path, metavar="DIR",
                        help="output folder (created if missing)")
    parser.add_argument("--mesh", type=Path, metavar="FILE",
                        help="input mesh (default: sample_meshes/registry/lion-head.off of the "
                             "repository, else pymeshlab's bunny sample)")
    args = parser.parse_args(argv)
    try:
        mesh = args.mesh if args.mesh is not None else default_mesh()
        result = run_pipeline(mesh)
        paths = write_outputs(result, args.out)
    except Exception as e:  # any failure: one clear line, no traceback
        message = " ".join(str(e).split()) or type(e).__name__  # pymeshlab's are multi-line
        print(f"{parser.prog}: error: {message}", file=sys.stderr)
        return 1
    for path in paths:
        print(path)
    for line in summary(result):
        print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
