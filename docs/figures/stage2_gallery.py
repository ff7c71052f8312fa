"""Render the stage 2 (raw feature regions) figures into docs/images/ and tabulate the regions.

- ``stage2_raw_regions.png``: convex (red) and concave (blue) raw regions, purple where a
  vertex is in both, with default parameters on seven registry meshes (the style of the
  paper's Fig. 8).
- ``stage2_weights_vs_regions.png``: on the lion-head and the fandisk, the convex weight of
  stage 1 next to the inside of the level set (before noise removal) and the raw regions.
- ``stage2_noise_removal.png``: raw regions of the lion-head, the man (upper body) and the
  bunny for several sizes of the noise removal (``min_region_percent`` = ``max_hole_percent``).

It also prints a Markdown table of the regions found with default parameters and writes it to
``docs/stage2_region_counts.md``; ``--sweep`` prints region counts for a grid of thresholds and
noise-removal sizes as well.

Run from the repository after ``make setup``: ``.venv/bin/python docs/figures/stage2_gallery.py``
(``--out DIR`` writes the pictures elsewhere, ``--table FILE`` the table, ``--size N`` sets the
size of each picture).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pymeshlab
from common import (
    IMAGES,
    REPO,
    UPPER_PARTS,
    VIEWS,
    grid_with_strips,
    load_registry_mesh,
    markdown_table,
    plural,
    tile_size,
    upper_faces,
)
from PIL import Image

import meshlab_featreg
from meshlab_featreg.analysis import subdivide_midpoints, submesh
from meshlab_featreg.layers import raw_feature_regions
from meshlab_featreg.names import KIND_CODES, KINDS
from meshlab_featreg.palette import region_colors
from meshlab_featreg.render import View, render_grid, render_image

MESHES = ("lion-head", "mannequin-devil", "fandisk", "man", "bunny00", "rotor", "blade")

#: The colours of these pictures: the surface, the regions of each kind and both.
GREY = (205, 205, 210)
COLORS = {"convex": (215, 38, 38), "concave": (40, 90, 215)}
PURPLE = (150, 50, 175)

#: Noise-removal sizes (percent of the mesh area) compared in ``stage2_noise_removal.png``, and
#: the meshes (the tall ones in part, ``UPPER_PARTS``).
NOISE_SETTINGS = (0.0, 0.02, 0.03, 0.05, 0.2)
NOISE_MESHES = ("lion-head", "man", "bunny00")
DISPLAY_FACES = 15000  # coarser meshes are refined for display
MAX_WIDTH = 2400  # pixels, of a figure with one picture per noise-removal setting

SWEEP_THRESHOLDS = (0.3, 0.4, 0.5)
SWEEP_SIZES = (0.0, 0.02, 0.03, 0.05, 0.1, 0.2)


@dataclass
class RawKind:
    """Stage 1 and stage 2 of one feature kind on one mesh."""

    weights: np.ndarray  # u0: stage 1 weight per vertex
    region: np.ndarray  # raw region id per vertex, -1 outside
    level_set: np.ndarray  # final level set, before noise removal (inside where > 0)
    stats: dict  # what the stage 2 filter returns

    @property
    def selected(self) -> np.ndarray:
        """Vertices in a raw region."""
        return self.region >= 0


@dataclass
class RawMesh:
    """Both feature kinds on one mesh; the MeshSet is kept alive with its mesh."""

    name: str
    meshset: pymeshlab.MeshSet
    vertices: np.ndarray
    faces: np.ndarray
    kinds: dict[str, RawKind] = field(default_factory=dict)


def raw_regions(ms: pymeshlab.MeshSet, kind: str, **params: float) -> RawKind:
    """Stage 1 (default normalization) for ``kind``, then stage 2 with ``params`` (defaults for
    the others; a kind without any feature has no region)."""
    ms.compute_scalar_feature_weights_by_hinge_angle(feature_kind=KIND_CODES[kind])
    u0 = ms.current_mesh().vertex_scalar_array().copy()
    r = raw_feature_regions(ms, **params)
    return RawKind(u0, r.region, r.level_set, r.stats)


def stage2_defaults(ms: pymeshlab.MeshSet) -> dict[str, float]:
    """Default parameters of stage 2 (``ms`` must hold a mesh), rounded to 6 digits."""
    values = ms.filter_parameter_values("compute_selection_raw_feature_regions")
    return {k: float(f"{v:.6g}") for k, v in values.items()}


def defaults_text(d: Mapping[str, float]) -> str:
    """The stage 2 defaults that shape the regions, for figure titles."""
    return (
        f"T = {d['threshold']:g}, lambda1 = {d['lambda1']:g}, lambda2 = {d['lambda2']:g}, "
        f"nu = {d['nu']:g}, min_region_percent = {d['min_region_percent']:g}, "
        f"max_hole_percent = {d['max_hole_percent']:g}"
    )


def run_mesh(name: str, **params: float) -> RawMesh:
    """Both kinds of raw regions on the registry mesh ``name``."""
    ms = load_registry_mesh(name)
    m = ms.current_mesh()
    result = RawMesh(name, ms, m.vertex_matrix().copy(), m.face_matrix().copy())
    for kind in KINDS:
        result.kinds[kind] = raw_regions(ms, kind, **params)
    return result


def render_regions(
    vertices: np.ndarray,
    faces: np.ndarray,
    convex: np.ndarray | None,
    concave: np.ndarray | None,
    view: View,
    size: tuple[int, int],
) -> Image.Image:
    """Picture of the regions (red convex, blue concave, purple both); coarse meshes are refined
    for display (:func:`~meshlab_featreg.analysis.subdivide_midpoints`, until they have
    ``DISPLAY_FACES`` faces) since colours are interpolated across each triangle."""
    n = len(vertices)
    masks = [m if m is not None else np.zeros(n, bool) for m in (convex, concave)]
    v, f = vertices, faces
    while len(f) < DISPLAY_FACES:
        v, f, masks = subdivide_midpoints(v, f, masks)
    colors = region_colors(masks[0], masks[1], GREY, COLORS, PURPLE)
    return render_image(v, f, colors, view=view, size=size, fit="tight")


def percent(mask: np.ndarray) -> float:
    """Percentage of True entries."""
    return 100.0 * float(np.count_nonzero(mask)) / max(len(mask), 1)


def raw_regions_figure(
    results: Sequence[RawMesh], defaults: Mapping[str, float], out: Path, size: int
) -> Path:
    """``stage2_raw_regions.png``: both kinds of raw regions on every mesh."""
    columns = 3
    cells = []
    for r in results:
        cx, cc = r.kinds["convex"], r.kinds["concave"]
        picture = render_regions(
            r.vertices, r.faces, cx.selected, cc.selected, VIEWS[r.name], tile_size(r.name, size, columns)
        )
        caption = (
            f"{r.name}: {cx.stats['regions']} convex / {cc.stats['regions']} concave\n"
            f"{len(r.vertices)} vertices"
        )
        cells.append((r.name, picture, caption))
    return grid_with_strips(
        out / "stage2_raw_regions.png",
        cells,
        columns,
        f"Stage 2 raw feature regions, default parameters\n"
        f"({defaults_text(defaults)}):\n"
        f"red convex, blue concave, purple both",
    )


def weights_vs_regions_figure(
    results: Sequence[RawMesh], defaults: Mapping[str, float], out: Path, size: int
) -> Path:
    """``stage2_weights_vs_regions.png``: convex weight, inside of the level set and raw
    regions of the lion-head and the fandisk."""
    t = defaults["threshold"]
    pictures, labels = [], []
    for r in results:
        k = r.kinds["convex"]
        inside = k.level_set > 0
        pictures.append(
            render_image(
                r.vertices,
                r.faces,
                scalar=k.weights,
                value_range=(-1.0, 1.0),
                colorbar=True,
                view=VIEWS[r.name],
                size=(size, size),
                fit="tight",
            )
        )
        labels.append(
            f"{r.name}: convex weight u0 (stage 1)\n"
            f"{percent(k.weights > t):.1f} % of the vertices above T = {t:g}"
        )
        pictures.append(render_regions(r.vertices, r.faces, inside, None, VIEWS[r.name], (size, size)))
        labels.append(
            f"level set inside (phi > 0), before noise removal\n"
            f"{percent(inside):.1f} % of the vertices, "
            f"{plural(k.stats['iterations'], 'iteration')}"
        )
        pictures.append(render_regions(r.vertices, r.faces, k.selected, None, VIEWS[r.name], (size, size)))
        labels.append(
            f"raw regions: {k.stats['regions']} ({k.stats['removed_regions']} small "
            f"removed, {plural(k.stats['filled_holes'], 'hole')} filled)\n"
            f"{percent(k.selected):.1f} % of the vertices"
        )
    path = out / "stage2_weights_vs_regions.png"
    render_grid(
        path,
        pictures,
        columns=3,
        labels=labels,
        title=f"What the level set selects: convex, default parameters\n({defaults_text(defaults)})",
    )
    return path


def noise_removal_figure(defaults: Mapping[str, float], out: Path, size: int) -> Path:
    """``stage2_noise_removal.png``: raw regions for several noise-removal sizes."""
    size = min(size, MAX_WIDTH // len(NOISE_SETTINGS) - 16)
    pictures, labels = [], []
    for name in NOISE_MESHES:
        ms = load_registry_mesh(name)
        m = ms.current_mesh()
        v, f = m.vertex_matrix().copy(), m.face_matrix().copy()
        index = np.arange(len(v))
        shown = upper_faces(name, v, f)
        if shown is not None:
            v, f, index = submesh(v, f, shown)
        for p in NOISE_SETTINGS:
            cx, cc = (raw_regions(ms, kind, min_region_percent=p, max_hole_percent=p) for kind in KINDS)
            pictures.append(
                render_regions(v, f, cx.selected[index], cc.selected[index], VIEWS[name], (size, size))
            )
            setting = "no noise removal" if p == 0 else f"{p:g} %"
            if p == defaults["min_region_percent"] == defaults["max_hole_percent"]:
                setting += " (default)"
            labels.append(f"{name}: {setting}\n{cx.stats['regions']} convex / {cc.stats['regions']} concave")
    path = out / "stage2_noise_removal.png"
    close_ups = ", ".join(f"{n}: upper {100 * c[1]:g} % shown" for n, c in UPPER_PARTS.items())
    render_grid(
        path,
        pictures,
        columns=len(NOISE_SETTINGS),
        labels=labels,
        title="Noise removal: raw regions (red convex, blue concave) with "
        f"T = {defaults['threshold']:g} and "
        "min_region_percent = max_hole_percent = the given percentage of the mesh "
        f"area\n(regions smaller than it dropped, holes smaller than it filled; "
        f"region counts of the whole mesh; {close_ups})",
    )
    return path


def region_table(results: Sequence[RawMesh]) -> str:
    """Markdown table of the raw regions with default parameters (convex / concave pairs)."""
    header = (
        "mesh",
        "vertices",
        "convex regions",
        "concave regions",
        "iterations (convex / concave)",
        "converged",
        "% vertices selected (convex / concave)",
        "removed small regions (convex / concave)",
        "filled holes (convex / concave)",
    )
    rows = []
    for r in results:
        cx, cc = r.kinds["convex"], r.kinds["concave"]

        def pair(key: str) -> str:
            """The convex and the concave value of ``key``."""
            return f"{cx.stats[key]} / {cc.stats[key]}"

        flags = ["yes" if k.stats["converged"] else "no" for k in (cx, cc)]
        rows.append(
            (
                r.name,
                len(r.vertices),
                cx.stats["regions"],
                cc.stats["regions"],
                pair("iterations"),
                "yes" if flags == ["yes", "yes"] else " / ".join(flags),
                f"{percent(cx.selected):.1f} / {percent(cc.selected):.1f}",
                pair("removed_regions"),
                pair("filled_holes"),
            )
        )
    return markdown_table(header, "lrrrrlrrr", rows)


def sweep_table(names: Sequence[str]) -> str:
    """Markdown table of the region counts (convex / concave) for every threshold in
    ``SWEEP_THRESHOLDS`` and noise-removal size in ``SWEEP_SIZES``
    (``min_region_percent`` = ``max_hole_percent``)."""
    rows = []
    for name in names:
        ms = load_registry_mesh(name)
        for t in SWEEP_THRESHOLDS:
            cells = []
            for p in SWEEP_SIZES:
                r = [
                    raw_regions(ms, kind, threshold=t, min_region_percent=p, max_hole_percent=p)
                    for kind in KINDS
                ]
                cells.append(f"{r[0].stats['regions']} / {r[1].stats['regions']}")
            rows.append((name, f"{t:g}", *cells))
    header = ("mesh", "T", *(f"{p:g} %" for p in SWEEP_SIZES))
    return markdown_table(header, "lr" + "r" * len(SWEEP_SIZES), rows)


def main() -> int:
    """Write the table, render the figures (and print the sweep); print paths and seconds."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=IMAGES)
    parser.add_argument("--table", type=Path, default=REPO / "docs" / "stage2_region_counts.md")
    parser.add_argument("--size", type=int, default=560, help="pixels per picture")
    parser.add_argument(
        "--sweep",
        action="store_true",
        help="also print region counts for a grid of T and noise-removal sizes",
    )
    args = parser.parse_args()
    meshlab_featreg.load()
    args.out.mkdir(parents=True, exist_ok=True)

    start = time.perf_counter()
    results = [run_mesh(name) for name in MESHES]
    defaults = stage2_defaults(results[0].meshset)
    table = region_table(results)
    print(table)
    args.table.parent.mkdir(parents=True, exist_ok=True)
    args.table.write_text(
        "# Stage 2 raw feature regions with default parameters\n\n"
        "Written by `docs/figures/stage2_gallery.py`: stage 1 and stage 2 with default parameters "
        f"({defaults_text(defaults)}, dt = {defaults['dt']:g}) for each feature kind.\n\n" + table + "\n"
    )
    print(f"\n{args.table} ({time.perf_counter() - start:.1f} s)")

    by_name = {r.name: r for r in results}
    figures = (
        lambda: raw_regions_figure(results, defaults, args.out, args.size),
        lambda: weights_vs_regions_figure(
            [by_name["lion-head"], by_name["fandisk"]], defaults, args.out, args.size
        ),
        lambda: noise_removal_figure(defaults, args.out, args.size),
    )
    for make in figures:
        start = time.perf_counter()
        path = make()
        print(f"{path} ({time.perf_counter() - start:.1f} s, {path.stat().st_size / 1e6:.2f} MB)")
    if args.sweep:
        print(
            "\nRegion counts (convex / concave) by threshold T and noise-removal size "
            "(min_region_percent = max_hole_percent):\n"
        )
        print(sweep_table(MESHES))
    return 0


if __name__ == "__main__":
    sys.exit(main())
