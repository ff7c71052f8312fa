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

Run from the repository after ``make setup``: ``.venv/bin/python scripts/render_stage2_gallery.py``
(``--out DIR`` writes the pictures elsewhere, ``--table FILE`` the table, ``--size N`` sets the
size of each picture).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pymeshlab
from PIL import Image
from render_stage1_gallery import CONCAVE, CONVEX, REPO, load_mesh
from render_stage1_gallery import VIEWS as STAGE1_VIEWS

import meshlab_featreg
from meshlab_featreg.render import View, render_grid, render_image

MESHES = ("lion-head", "mannequin-devil", "fandisk", "man", "bunny00", "rotor", "blade")
WIDE_MESHES = ("blade",)  # long and thin: drawn as a strip across the whole figure

#: Views of stage 1 plus the meshes it does not show.
VIEWS: dict[str, View] = {
    **STAGE1_VIEWS,
    "man": {"direction": (0.3, -1.0, 0.1), "up": (0, 0, 1)},
    "blade": {"direction": (0.0, 0.15, 1.0), "up": (-1, 0, 0)},
}

KINDS = ((CONVEX, "convex"), (CONCAVE, "concave"))
GREY = np.array((205, 205, 210), dtype=np.uint8)
RED = np.array((215, 38, 38), dtype=np.uint8)
BLUE = np.array((40, 90, 215), dtype=np.uint8)
PURPLE = np.array((150, 50, 175), dtype=np.uint8)

#: Noise-removal sizes (percent of the mesh area) compared in ``stage2_noise_removal.png``,
#: the meshes, and the part of a mesh shown there (axis, fraction of its extent from the top).
NOISE_SETTINGS = (0.0, 0.02, 0.03, 0.05, 0.2)
NOISE_MESHES = ("lion-head", "man", "bunny00")
CLOSE_UPS: dict[str, tuple[int, float]] = {"man": (2, 0.5)}
DISPLAY_FACES = 15000  # coarser meshes are refined for display
MAX_WIDTH = 2400  # pixels, of a figure with one picture per noise-removal setting

SWEEP_THRESHOLDS = (0.3, 0.4, 0.5)
SWEEP_SIZES = (0.0, 0.02, 0.03, 0.05, 0.1, 0.2)


@dataclass
class KindResult:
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
class MeshResult:
    """Both feature kinds on one mesh; the MeshSet is kept alive with its mesh."""

    name: str
    meshset: pymeshlab.MeshSet
    vertices: np.ndarray
    faces: np.ndarray
    kinds: dict[int, KindResult] = field(default_factory=dict)


def raw_regions(ms: pymeshlab.MeshSet, kind: int, **params: float) -> KindResult:
    """Stage 1 (default normalization) for ``kind``, then stage 2 with ``params`` (defaults for
    the others)."""
    ms.compute_scalar_feature_weights_by_hinge_angle(feature_kind=kind)
    u0 = ms.current_mesh().vertex_scalar_array().copy()
    stats = dict(ms.compute_selection_raw_feature_regions(**params))
    m = ms.current_mesh()
    region = np.rint(m.vertex_custom_scalar_attribute_array("featreg_raw_region")).astype(int)
    level_set = m.vertex_custom_scalar_attribute_array("featreg_level_set").copy()
    return KindResult(u0, region, level_set, stats)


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


def run_mesh(name: str, **params: float) -> MeshResult:
    """Both kinds of raw regions on the registry mesh ``name``."""
    ms = load_mesh(name)
    m = ms.current_mesh()
    result = MeshResult(name, ms, m.vertex_matrix().copy(), m.face_matrix().copy())
    for kind, _ in KINDS:
        result.kinds[kind] = raw_regions(ms, kind, **params)
    return result


def region_colors(convex: np.ndarray, concave: np.ndarray) -> np.ndarray:
    """Per-vertex RGB: red in a convex region, blue in a concave one, purple in both, grey
    elsewhere."""
    rgb = np.tile(GREY, (len(convex), 1))
    rgb[convex & ~concave] = RED
    rgb[concave & ~convex] = BLUE
    rgb[convex & concave] = PURPLE
    return rgb


def refine(
    vertices: np.ndarray, faces: np.ndarray, masks: Sequence[np.ndarray]
) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
    """Midpoint subdivision for display (each triangle into four, the surface unchanged); a new
    vertex is in a mask if both ends of its edge are, so that region boundaries get sharper
    while one-vertex-wide strips stay visible."""
    f = np.asarray(faces, dtype=np.int64)
    edges = np.sort(np.vstack([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    unique, index = np.unique(edges, axis=0, return_inverse=True)
    mid = len(vertices) + index.ravel().reshape(3, -1).T  # midpoints of edges 01, 12, 20
    v = np.vstack([vertices, 0.5 * (vertices[unique[:, 0]] + vertices[unique[:, 1]])])
    out = [np.concatenate([m, m[unique[:, 0]] & m[unique[:, 1]]]) for m in masks]
    a, b, c = f.T
    ab, bc, ca = mid.T
    f4 = np.vstack([np.column_stack(t) for t in ((a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca))])
    return v, f4, out


def render_regions(
    vertices: np.ndarray,
    faces: np.ndarray,
    convex: np.ndarray | None,
    concave: np.ndarray | None,
    view: View,
    size: tuple[int, int],
) -> Image.Image:
    """Picture of the regions (see :func:`region_colors`); coarse meshes are refined for display
    (:func:`refine`, until they have ``DISPLAY_FACES`` faces) since colours are interpolated
    across each triangle."""
    n = len(vertices)
    masks = [m if m is not None else np.zeros(n, bool) for m in (convex, concave)]
    v, f = vertices, faces
    while len(f) < DISPLAY_FACES:
        v, f, masks = refine(v, f, masks)
    return render_image(v, f, region_colors(masks[0], masks[1]), view=view, size=size, fit="tight")


def percent(mask: np.ndarray) -> float:
    """Percentage of True entries."""
    return 100.0 * float(np.count_nonzero(mask)) / max(len(mask), 1)


def tile_size(name: str, size: int, columns: int) -> tuple[int, int]:
    """Picture size of a mesh: square, or a strip as wide as ``columns`` squares for the long
    thin meshes."""
    if name in WIDE_MESHES:
        return columns * size, max(size // 3, 120)
    return size, size


def stack(path: Path, pictures: Sequence[Path]) -> Path:
    """The pictures one above the other, centred, into the PNG ``path``."""
    images = [Image.open(p).convert("RGB") for p in pictures]
    width = max(im.width for im in images)
    out = Image.new("RGB", (width, sum(im.height for im in images)), (255, 255, 255))
    y = 0
    for im in images:
        out.paste(im, ((width - im.width) // 2, y))
        y += im.height
    out.save(path, format="PNG", optimize=True)
    return path


def grid_with_strips(
    path: Path, cells: Iterable[tuple[str, Image.Image, str]], columns: int, title: str
) -> Path:
    """A grid of square pictures with ``title`` above and any wide strips below it, each with
    its caption. ``cells``: ``(mesh name, picture, caption)``."""
    cells = list(cells)
    squares = [(p, c) for n, p, c in cells if n not in WIDE_MESHES]
    strips = [(p, c) for n, p, c in cells if n in WIDE_MESHES]
    with tempfile.TemporaryDirectory() as tmp:
        parts = [
            render_grid(
                Path(tmp) / "grid.png",
                [p for p, _ in squares],
                columns=columns,
                labels=[c for _, c in squares],
                title=title,
            )
        ]
        for k, (picture, caption) in enumerate(strips):
            parts.append(render_grid(Path(tmp) / f"strip{k}.png", [picture], columns=1, labels=[caption]))
        return stack(path, parts)


def raw_regions_figure(
    results: Sequence[MeshResult], defaults: Mapping[str, float], out: Path, size: int
) -> Path:
    """``stage2_raw_regions.png``: both kinds of raw regions on every mesh."""
    columns = 3
    cells = []
    for r in results:
        cx, cc = r.kinds[CONVEX], r.kinds[CONCAVE]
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


def plural(n: int, word: str) -> str:
    """``n`` and ``word``, with an s unless n is 1."""
    return f"{n} {word}{'' if n == 1 else 's'}"


def weights_vs_regions_figure(
    results: Sequence[MeshResult], defaults: Mapping[str, float], out: Path, size: int
) -> Path:
    """``stage2_weights_vs_regions.png``: convex weight, inside of the level set and raw
    regions of the lion-head and the fandisk."""
    t = defaults["threshold"]
    pictures, labels = [], []
    for r in results:
        k = r.kinds[CONVEX]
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


def upper_part(
    vertices: np.ndarray, faces: np.ndarray, axis: int, fraction: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The part of a mesh whose faces lie in the upper ``fraction`` of its extent along
    ``axis``: ``(vertices, faces, index)``, ``index`` the original number of each vertex kept."""
    x = vertices[:, axis]
    cut = x.max() - fraction * (x.max() - x.min())
    f = faces[np.all(x[faces] >= cut, axis=1)]
    index, f = np.unique(f, return_inverse=True)
    return vertices[index], f.reshape(-1, 3), index


def noise_removal_figure(defaults: Mapping[str, float], out: Path, size: int) -> Path:
    """``stage2_noise_removal.png``: raw regions for several noise-removal sizes."""
    size = min(size, MAX_WIDTH // len(NOISE_SETTINGS) - 16)
    pictures, labels = [], []
    for name in NOISE_MESHES:
        ms = load_mesh(name)
        m = ms.current_mesh()
        v, f = m.vertex_matrix().copy(), m.face_matrix().copy()
        index = np.arange(len(v))
        if name in CLOSE_UPS:
            v, f, index = upper_part(v, f, *CLOSE_UPS[name])
        for p in NOISE_SETTINGS:
            cx, cc = (raw_regions(ms, kind, min_region_percent=p, max_hole_percent=p) for kind, _ in KINDS)
            pictures.append(
                render_regions(v, f, cx.selected[index], cc.selected[index], VIEWS[name], (size, size))
            )
            setting = "no noise removal" if p == 0 else f"{p:g} %"
            if p == defaults["min_region_percent"] == defaults["max_hole_percent"]:
                setting += " (default)"
            labels.append(f"{name}: {setting}\n{cx.stats['regions']} convex / {cc.stats['regions']} concave")
    path = out / "stage2_noise_removal.png"
    close_ups = ", ".join(f"{n}: upper {100 * c[1]:g} % shown" for n, c in CLOSE_UPS.items())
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


def region_table(results: Sequence[MeshResult]) -> str:
    """Markdown table of the raw regions with default parameters (convex / concave pairs)."""
    rows = [
        "| mesh | vertices | convex regions | concave regions | iterations (convex / concave) "
        "| converged | % vertices selected (convex / concave) | removed small regions "
        "(convex / concave) | filled holes (convex / concave) |",
        "|---|---:|---:|---:|---:|---|---:|---:|---:|",
    ]
    for r in results:
        cx, cc = r.kinds[CONVEX], r.kinds[CONCAVE]

        def pair(key: str) -> str:
            return f"{cx.stats[key]} / {cc.stats[key]}"

        flags = ["yes" if k.stats["converged"] else "no" for k in (cx, cc)]
        converged = "yes" if flags == ["yes", "yes"] else " / ".join(flags)
        rows.append(
            f"| {r.name} | {len(r.vertices)} | {cx.stats['regions']} | "
            f"{cc.stats['regions']} | {pair('iterations')} | {converged} | "
            f"{percent(cx.selected):.1f} / {percent(cc.selected):.1f} | "
            f"{pair('removed_regions')} | {pair('filled_holes')} |"
        )
    return "\n".join(rows)


def sweep_table(names: Sequence[str]) -> str:
    """Markdown table of the region counts (convex / concave) for every threshold in
    ``SWEEP_THRESHOLDS`` and noise-removal size in ``SWEEP_SIZES``
    (``min_region_percent`` = ``max_hole_percent``)."""
    header = "| mesh | T | " + " | ".join(f"{p:g} %" for p in SWEEP_SIZES) + " |"
    rows = [header, "|---|---:|" + "---:|" * len(SWEEP_SIZES)]
    for name in names:
        ms = load_mesh(name)
        for t in SWEEP_THRESHOLDS:
            cells = []
            for p in SWEEP_SIZES:
                counts = [
                    raw_regions(ms, kind, threshold=t, min_region_percent=p, max_hole_percent=p).stats[
                        "regions"
                    ]
                    for kind, _ in KINDS
                ]
                cells.append(f"{counts[0]} / {counts[1]}")
            rows.append(f"| {name} | {t:g} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=REPO / "docs" / "images")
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
        "Written by `scripts/render_stage2_gallery.py`: stage 1 (default normalization, robust "
        "scale) and stage 2 with default parameters "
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
