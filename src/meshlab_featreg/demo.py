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

All stages run with their default parameters, through :func:`meshlab_featreg.extract` (the
PLY and OBJ files are :meth:`FeatureResult.save`'s). The helpers :func:`smooth_feature_regions`
and :func:`boundary_polylines` (from :mod:`meshlab_featreg.api`, importable from here as well)
read what stages 3 and 4 write.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import NoReturn

from . import palette
from .api import (  # noqa: F401
    CURVE_NAMES,
    Boundary,
    CurveResult,
    FeatureResult,
    SmoothResult,
    boundary_polylines,
    extract,
    feature_curves,
    smooth_feature_regions,
)

DEFAULT_MESH = Path("sample_meshes") / "registry" / "lion-head.off"
KINDS = (("convex", 0), ("concave", 1))

GREY, RED, BLUE, PURPLE = palette.SURFACE, palette.REGION["convex"], palette.REGION["concave"], palette.BOTH
DARK = palette.DARK


class _Parser(argparse.ArgumentParser):
    """Argument errors as one line and exit status 1."""

    def error(self, message: str) -> NoReturn:
        self.exit(1, f"{self.prog}: error: {message}\n")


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


def run_pipeline(mesh: Path) -> FeatureResult:
    """The four stages with default parameters for both kinds on ``mesh``
    (:func:`meshlab_featreg.extract`)."""
    return extract(mesh)


#: Per-vertex RGB of the regions (:func:`meshlab_featreg.palette.region_colors`).
region_colors = palette.region_colors


def write_outputs(result: FeatureResult, out: Path, size: int = 600) -> list[Path]:
    """Write the PLY, the OBJ files and the PNG of :func:`run_pipeline`'s result into ``out``;
    return their paths."""
    from .render import auto_view, render_grid, render_image

    paths = result.save(out / result.name, summary=False)
    view = auto_view(result.vertices, result.faces)
    common = dict(view=view, size=(size, size), fit="tight")
    pictures = [
        render_image(
            result.vertices,
            result.faces,
            scalar=result.weights[kind],
            value_range=(-1.0, 1.0),
            colorbar=True,
            **common,
        )
        for kind, _ in KINDS
    ]
    colors = region_colors(result.regions["convex"] >= 0, result.regions["concave"] >= 0)
    for polylines, width in ((result.boundaries, 1.5), (result.curves, 2.0)):
        lines = [(p, DARK[kind]) for kind, _ in KINDS for p in polylines[kind]]
        pictures.append(
            render_image(
                result.vertices,
                result.faces,
                colors,
                polylines=[p for p, _ in lines],
                polyline_colors=[c for _, c in lines],
                line_width=width,
                **common,
            )
        )
    counts = result.counts()
    labels = [f"{result.name}: {kind} weight (stage 1)" for kind, _ in KINDS]
    labels.append(
        f"smooth regions (stage 3) and their boundaries:\n"
        f"{counts['convex']['regions']} convex (red), "
        f"{counts['concave']['regions']} concave (blue)"
    )
    labels.append(
        f"feature curves (stage 4):\n{counts['convex']['curves']} ridges (red), "
        f"{counts['concave']['curves']} ravines (blue)"
    )
    png = render_grid(out / f"{result.name}_features.png", pictures, columns=2, labels=labels)
    paths.append(png)
    return paths


def summary(result: FeatureResult) -> list[str]:
    """A line on the mesh, then one line per kind: regions raw / smooth, selected vertices and
    the stage 3 energy J before and after."""

    def count(n: int, word: str, plural: str | None = None) -> str:
        return f"{n} {word if n == 1 else plural or word + 's'}"

    lines = [f"{result.name}: {len(result.vertices)} vertices, {len(result.faces)} faces"]
    for kind, c in result.counts().items():
        s = result.stats[kind]["smooth_regions"] or {"energy_before": 0.0, "energy_after": 0.0}
        lines.append(
            f"{kind}: {count(c['raw_regions'], 'raw region')} "
            f"({count(c['raw_region_vertices'], 'vertex', 'vertices')})"
            f" -> {c['regions']} smooth "
            f"({count(c['region_vertices'], 'vertex', 'vertices')}, "
            f"{count(c['boundaries'], 'boundary curve')}); "
            f"J {float(s['energy_before']):.4g} -> {float(s['energy_after']):.4g}; "
            f"{count(c['curves'], CURVE_NAMES[kind][:-1])}"
        )
    return lines


def main(argv: Sequence[str] | None = None) -> int:
    parser = _Parser(
        prog="python -m meshlab_featreg.demo",
        description="Run the four stages (feature weights, raw feature regions, "
        "smooth feature regions, feature curves) for convex and concave "
        "features of a mesh; write a PLY file, the boundaries and curves "
        "as OBJ files and a PNG picture.",
    )
    parser.add_argument(
        "--out", required=True, type=Path, metavar="DIR", help="output folder (created if missing)"
    )
    parser.add_argument(
        "--mesh",
        type=Path,
        metavar="FILE",
        help="input mesh (default: sample_meshes/registry/lion-head.off of the "
        "repository, else pymeshlab's bunny sample)",
    )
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
