"""Render the stage 3 figure (raw against smooth feature-region boundaries, in the style of the
paper's Fig. 4 and Fig. 6) into docs/images/ and tabulate how much smoother the boundaries get.

- ``stage3_raw_vs_smooth.png``: for the lion-head, the mannequin-devil, the fandisk and the man,
  convex (light red) and concave (light blue) regions. "Raw" pictures show the raw region of
  stage 2 bounded by its midpoint contour (every point at the middle of its edge, the boundary
  a level-set method draws); "smooth" pictures show the region of stage 3 with default
  parameters bounded by its optimised contour (the boundary layer the filter adds); the
  colours end exactly at the drawn contour (faces are cut along it). Close-ups (``CLOSE_UPS``:
  the lion's eyes and mouth, a groove of the fandisk, the mannequin's eye and the man's face)
  add the mesh edges and show, on top of the raw region, the contour of stage 3 with alpha = 0
  as well (the same region, the points slid along their edges to minimise the internal energy)
  and, under the smooth contour, the raw midpoint contour for reference.

It prints a Markdown table per mesh and kind (regions, loops, vertices raw -> smooth, symmetric
difference, sum of squared turning angles of the boundaries, J and I before and after) and
writes it to ``docs/stage3_smoothness.md``.

Run from the repository after ``make setup``: ``.venv/bin/python docs/figures/stage3_gallery.py``
(``--out DIR`` writes the picture elsewhere, ``--table FILE`` the table, ``--size N`` sets the
size of each picture).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from common import (
    IMAGES,
    LIGHT_REGION,
    LIGHT_SURFACE,
    REPO,
    VIEWS,
    markdown_table,
    registry_path,
    upper_faces,
    upper_part_text,
)
from PIL import Image

import meshlab_featreg
from meshlab_featreg import FeatureResult, KindResult
from meshlab_featreg.analysis import squared_turning_angles, submesh, unique_edges, vertex_areas
from meshlab_featreg.contours import EdgeContour, contour_on_edges, cut_along, midpoint_contour
from meshlab_featreg.names import KINDS
from meshlab_featreg.render import (
    View,
    quantize_png,
    render_grid,
    render_image,
    resolve_camera,
    stack_pictures,
)

MESHES = ("lion-head", "mannequin-devil", "fandisk", "man")

GREY = np.array(LIGHT_SURFACE, dtype=np.uint8)
REGION = {kind: np.array(color, dtype=np.uint8) for kind, color in LIGHT_REGION.items()}
LINE = (15, 15, 15)  # the boundary a picture is about
SLID = (0, 105, 45)  # stage 3 with alpha = 0 (close-ups of the raw region)
REFERENCE = (120, 120, 120)  # the raw midpoint contour over the smooth region (close-ups)
WIRE = (170, 170, 176)  # mesh edges (close-ups)


@dataclass(frozen=True)
class CloseUp:
    """A part of a mesh shown large: a square window of half-width ``half_size`` around
    ``center`` seen from ``view`` (both lengths in units of the mesh's bounding-box diagonal,
    the centre relative to the box's minimum corner); only the faces within ``depth`` times the
    half-width in front of or behind the centre are drawn."""

    mesh: str
    kind: str
    title: str
    center: tuple[float, float, float]
    half_size: float
    view: View
    depth: float = 2.0


_LION = VIEWS["lion-head"]
CLOSE_UPS: tuple[CloseUp, ...] = (
    CloseUp("lion-head", "convex", "eye", (0.109, 0.375, 0.48), 0.04, _LION),
    CloseUp("lion-head", "concave", "eye", (0.109, 0.375, 0.48), 0.04, _LION),
    CloseUp(
        "lion-head",
        "convex",
        "mouth",
        (0.165, 0.22, 0.635),
        0.05,
        {"direction": (-0.3, -0.1, 1.0), "up": (0, 1, 0)},
    ),
    CloseUp("fandisk", "concave", "groove", (0.457, 0.204, 0.468), 0.07, VIEWS["fandisk"]),
    CloseUp("mannequin-devil", "concave", "eye", (0.185, 0.094, 0.417), 0.04, VIEWS["mannequin-devil"]),
    CloseUp("man", "concave", "face", (0.16, 0.07, 0.80), 0.035, VIEWS["man"]),
)


# ------------------------------------------------------------------------------ the pipeline


@dataclass
class KindContours:
    """Stages 2 and 3 of one feature kind on one mesh."""

    raw: np.ndarray  # vertex in a raw region (stage 2)
    smooth: np.ndarray  # vertex in a smooth region (stage 3)
    raw_region: np.ndarray  # raw region id of each vertex (stage 3's numbering), -1
    smooth_region: np.ndarray  # smooth region id of each vertex (the same ids), -1
    raw_contour: EdgeContour  # midpoint contour of the raw regions
    slid_contour: EdgeContour  # stage 3 with alpha = 0: raw regions, points slid
    smooth_contour: EdgeContour  # stage 3 with default parameters
    stats: dict  # what stage 3 returned with default parameters


@dataclass
class MeshContours:
    """Both kinds on one mesh: the result of :func:`meshlab_featreg.extract` with default
    parameters and the contours of each kind."""

    result: FeatureResult
    kinds: dict[str, KindContours]

    @property
    def name(self) -> str:
        """The mesh's name."""
        return self.result.name

    @property
    def vertices(self) -> np.ndarray:
        """The mesh's vertices, (n, 3)."""
        return self.result.vertices

    @property
    def faces(self) -> np.ndarray:
        """The mesh's faces, (m, 3)."""
        return self.result.faces


def kind_contours(
    smooth: KindResult, slid: KindResult, vertices: np.ndarray, faces: np.ndarray
) -> KindContours:
    """The raw regions (stage 2) with their midpoint contour, the contour of stage 3 with
    alpha = 0 (the raw regions kept, only the contour points slid) and that of stage 3 with
    default parameters, of one kind: ``smooth`` and ``slid`` are that kind's results with
    default parameters and with alpha = 0."""
    raw = smooth.raw_regions >= 0
    if not np.array_equal(slid.regions >= 0, raw):
        raise RuntimeError("stage 3 with alpha = 0 changed the raw regions")
    return KindContours(
        raw,
        smooth.regions >= 0,
        slid.regions,
        smooth.regions,
        midpoint_contour(faces, raw),
        contour_on_edges(vertices, faces, slid.regions, slid.boundary_polylines()),
        contour_on_edges(vertices, faces, smooth.regions, smooth.boundary_polylines()),
        smooth.stats["smooth_regions"],
    )


def run_mesh(name: str) -> MeshContours:
    """Both kinds on the registry mesh ``name``: all stages with default parameters, and with
    alpha = 0."""
    path = registry_path(name)
    smooth = meshlab_featreg.extract(path)
    slid = meshlab_featreg.extract(path, alpha=0.0)
    kinds = {
        kind: kind_contours(smooth.by_kind[kind], slid.by_kind[kind], smooth.vertices, smooth.faces)
        for kind in KINDS
    }
    return MeshContours(smooth, kinds)


# ---------------------------------------------------------------------------------- pictures


def region_picture(
    r: MeshContours,
    kind: str,
    inside: np.ndarray,
    cut: EdgeContour,
    lines: Sequence[tuple[EdgeContour, tuple[int, int, int]]],
    view: View,
    size: tuple[int, int],
    faces_kept: np.ndarray | None = None,
    wireframe: bool = False,
    line_width: float = 2.0,
    margin: float = 0.04,
) -> Image.Image:
    """The region ``inside`` in its kind's colour, cut exactly along the contour ``cut``, with
    the contours ``lines`` drawn in their colours (later ones on top) and, if asked, the mesh
    edges in thin light grey lines under them; only the faces in ``faces_kept`` (a mask,
    default all)."""
    v, f, side, origin = cut_along(r.vertices, r.faces, inside, cut)
    kept = np.ones(len(r.faces), dtype=bool) if faces_kept is None else faces_kept
    v, f, used = submesh(v, f, kept[origin])
    side = side[used]
    colors = np.where(side[:, None], REGION[kind], GREY).astype(np.uint8)
    on_kept = np.zeros(len(r.vertices), dtype=bool)
    on_kept[r.faces[kept]] = True
    polylines: list[np.ndarray] = []
    polyline_colors: list[tuple[int, int, int]] = []
    for contour, color in lines:
        drawn = contour.drawn(r.vertices, on_kept)
        polylines += drawn
        polyline_colors += [color] * len(drawn)
    common = dict(view=view, size=size, fit="tight", margin=margin)
    picture = render_image(
        v, f, colors, polylines=polylines, polyline_colors=polyline_colors, line_width=line_width, **common
    )
    if not wireframe:
        return picture
    # The mesh edges, thinner than the contours: a second picture with the edges only, used
    # wherever the first one shows no contour.
    e = unique_edges(r.faces[kept])
    wire = render_image(
        v, f, colors, polylines=list(r.vertices[e]), polyline_colors=[WIRE] * len(e), line_width=0.9, **common
    )
    plain = np.asarray(render_image(v, f, colors, **common), dtype=np.int16)
    a = np.asarray(picture)
    on_line = np.abs(a.astype(np.int16) - plain).max(axis=2) > 6
    out = np.asarray(wire).copy()
    out[on_line] = a[on_line]
    return Image.fromarray(out, "RGB")


def close_up_picture(
    r: MeshContours,
    kind: str,
    inside: np.ndarray,
    cut: EdgeContour,
    lines: Sequence[tuple[EdgeContour, tuple[int, int, int]]],
    close_up: CloseUp,
    size: int,
) -> Image.Image:
    """A square close-up: the part of the picture of :func:`region_picture` inside the
    close-up's window, with the mesh edges, ``size`` pixels wide."""
    v, f = r.vertices, r.faces
    lo, hi = v.min(axis=0), v.max(axis=0)
    diagonal = float(np.linalg.norm(hi - lo))
    center = lo + diagonal * np.asarray(close_up.center, dtype=float)
    half = close_up.half_size * diagonal
    cam = resolve_camera(close_up.view, v, f)
    d = v - center
    x, y, z = d @ cam.right, d @ cam.up, d @ cam.back
    window = (np.abs(x) <= half) & (np.abs(y) <= half) & (np.abs(z) <= close_up.depth * half)
    faces_kept = np.any(window[f], axis=1)
    # Render the kept faces (a little larger than the window), then cut the window out.
    big = int(round(1.4 * size))
    picture = region_picture(
        r,
        kind,
        inside,
        cut,
        lines,
        close_up.view,
        (big, big),
        faces_kept,
        wireframe=True,
        line_width=2.4,
        margin=0.0,
    )
    used = np.unique(f[faces_kept])
    fitted = resolve_camera(close_up.view, v[used], f).fitted(v[used], big, big)
    corners = center + half * np.array([-cam.right + cam.up, cam.right - cam.up])
    (x0, y0, _), (x1, y1, _) = fitted.project(corners, big, big, 0.0)
    box = tuple(int(round(c)) for c in (x0, y0, x1, y1))
    canvas = Image.new("RGB", (box[2] - box[0], box[3] - box[1]), (255, 255, 255))
    canvas.paste(picture, (-box[0], -box[1]))  # white where the window leaves the picture
    return canvas.resize((size, size), Image.LANCZOS)


# ------------------------------------------------------------------------------- the figure


def overview_cells(r: MeshContours, m: Metrics, kind: str, size: int) -> list[tuple[Image.Image, str]]:
    """The raw and the smooth picture of one kind on a whole mesh, with their captions."""
    k = r.kinds[kind]
    view, kept = VIEWS[r.name], upper_faces(r.name, r.vertices, r.faces)
    raw = region_picture(
        r, kind, k.raw, k.raw_contour, [(k.raw_contour, LINE)], view, (size, size), kept, line_width=1.3
    )
    smooth = region_picture(
        r,
        kind,
        k.smooth,
        k.smooth_contour,
        [(k.smooth_contour, LINE)],
        view,
        (size, size),
        kept,
        line_width=1.3,
    )
    part = upper_part_text(r.name)
    return [
        (
            raw,
            f"{r.name}{part}, {kind}: raw\n{m.regions} regions, {m.raw_vertices} vertices\n"
            f"sum theta^2 = {m.turning_raw:.0f}",
        ),
        (
            smooth,
            f"smooth, alpha = {m.alpha:g}\n{m.smooth_vertices} vertices, "
            f"{m.symdiff_area:.1f} % area changed\n"
            f"sum theta^2 = {m.turning_smooth:.0f} ({m.reduction:.1f}x less)",
        ),
    ]


def close_up_cells(results: Mapping[str, MeshContours], size: int) -> list[tuple[Image.Image, str]]:
    """Raw and smooth pictures of every close-up, with their captions."""
    cells = []
    for c in CLOSE_UPS:
        r = results[c.mesh]
        k = r.kinds[c.kind]
        raw = close_up_picture(
            r, c.kind, k.raw, k.raw_contour, [(k.raw_contour, LINE), (k.slid_contour, SLID)], c, size
        )
        smooth = close_up_picture(
            r,
            c.kind,
            k.smooth,
            k.smooth_contour,
            [(k.raw_contour, REFERENCE), (k.smooth_contour, LINE)],
            c,
            size,
        )
        cells += [
            (raw, f"{c.mesh} {c.title}, {c.kind}: raw region\nblack: midpoint contour, green: alpha = 0"),
            (
                smooth,
                f"{c.mesh} {c.title}, {c.kind}: smooth region\nblack: smooth contour, grey: raw midpoint",
            ),
        ]
    return cells


def figure(
    results: Sequence[MeshContours],
    metrics: Mapping[tuple[str, str], Metrics],
    out: Path,
    size: int,
    close_up_size: int,
) -> Path:
    """``stage3_raw_vs_smooth.png``: overviews of both kinds on every mesh, then close-ups."""
    alpha = next(iter(metrics.values())).alpha
    overview = [
        cell
        for r in results
        for kind in KINDS
        for cell in overview_cells(r, metrics[(r.name, kind)], kind, size)
    ]
    close = close_up_cells({r.name: r for r in results}, close_up_size)
    path = out / "stage3_raw_vs_smooth.png"
    overview_title = (
        "Stage 3: raw feature regions (stage 2, bounded by their midpoint "
        "contour) against smooth feature regions (stage 3, default "
        f"parameters, alpha = {alpha:g}, bounded by the optimised "
        "contour)\nlight red: convex, light blue: concave; sum theta^2: "
        "sum of squared turning angles of the boundaries (radians^2)"
    )
    close_up_title = (
        "Close-ups with the mesh edges. Raw: the midpoint contour "
        "(black) and the contour of stage 3 with alpha = 0 (green: "
        "the same region, points slid along their edges).\nSmooth: "
        "the smooth contour (black) over the raw midpoint contour "
        "(grey)"
    )
    with tempfile.TemporaryDirectory() as tmp:
        parts = [
            render_grid(
                Path(tmp) / f"{stem}.png",
                [p for p, _ in cells],
                columns=4,
                labels=[c for _, c in cells],
                font_size=18,
                title=title,
            )
            for stem, cells, title in (
                ("overview", overview, overview_title),
                ("close_ups", close, close_up_title),
            )
        ]
        stack_pictures(path, parts)
    return quantize_png(path)


# -------------------------------------------------------------------------------- the table


@dataclass
class Metrics:
    """Smoothness and fidelity of one kind on one mesh."""

    alpha: float
    regions: int
    loops: int
    raw_vertices: int
    smooth_vertices: int
    symdiff_vertices: float  # % of the raw region vertices
    symdiff_area: float  # % of the raw region area (vertex areas)
    turning_raw: float  # sum of squared turning angles: midpoint contour of the raw regions
    turning_slid: float  # stage 3 with alpha = 0
    turning_smooth: float  # stage 3 with default parameters
    area_kept: np.ndarray  # per region: area of the smooth region / area of the raw one
    stats: dict

    @property
    def reduction(self) -> float:
        """How many times smaller the squared turning angles of the smooth boundary are."""
        return self.turning_raw / self.turning_smooth if self.turning_smooth > 0 else float("inf")


def measure(r: MeshContours, kind: str, alpha: float) -> Metrics:
    """The :class:`Metrics` of one kind of ``r``."""
    k = r.kinds[kind]
    area = vertex_areas(r.vertices, r.faces)
    changed = k.raw != k.smooth
    raw_area = float(area[k.raw].sum())
    n_raw = int(np.count_nonzero(k.raw))
    ids = np.unique(k.raw_region[k.raw])
    raw_areas = np.bincount(k.raw_region[k.raw], weights=area[k.raw], minlength=len(ids) + 1)
    smooth_areas = np.bincount(k.smooth_region[k.smooth], weights=area[k.smooth], minlength=len(raw_areas))
    kept = smooth_areas[ids] / np.maximum(raw_areas[ids], 1e-300)
    return Metrics(
        alpha=alpha,
        regions=int(k.stats["regions"]),
        loops=int(k.stats["loops"]),
        raw_vertices=n_raw,
        smooth_vertices=int(np.count_nonzero(k.smooth)),
        symdiff_vertices=100.0 * np.count_nonzero(changed) / max(n_raw, 1),
        symdiff_area=100.0 * float(area[changed].sum()) / raw_area if raw_area > 0 else 0.0,
        turning_raw=squared_turning_angles(k.raw_contour.polylines(r.vertices)),
        turning_slid=squared_turning_angles(k.slid_contour.polylines(r.vertices)),
        turning_smooth=squared_turning_angles(k.smooth_contour.polylines(r.vertices)),
        area_kept=kept,
        stats=k.stats,
    )


#: The energies stage 3 returns before and after (J of Eq. 14, I of Eq. 17), for the table.
ENERGIES = ("energy_before", "energy_after", "internal_before", "internal_after")


def smoothness_table(results: Sequence[MeshContours], metrics: Mapping[tuple[str, str], Metrics]) -> str:
    """Markdown table of :class:`Metrics`, one row per mesh and kind."""
    header = (
        "mesh",
        "kind",
        "regions",
        "loops",
        "vertices raw → smooth",
        "sym. diff. (% of raw vertices)",
        "sym. diff. (% of raw area)",
        "Σθ² raw midpoint",
        "Σθ² α = 0",
        "Σθ² smooth",
        "reduction (raw / smooth)",
        "area kept per region, min / median / max",
        "regions below 50 %",
        "J before → after",
        "I before → after",
    )
    rows = []
    for r in results:
        for kind in KINDS:
            m = metrics[(r.name, kind)]
            s = {key: float(m.stats[key]) for key in ENERGIES}
            kept = m.area_kept
            rows.append(
                (
                    r.name,
                    kind,
                    m.regions,
                    m.loops,
                    f"{m.raw_vertices} → {m.smooth_vertices}",
                    f"{m.symdiff_vertices:.1f}",
                    f"{m.symdiff_area:.1f}",
                    f"{m.turning_raw:.0f}",
                    f"{m.turning_slid:.0f}",
                    f"{m.turning_smooth:.0f}",
                    f"{m.reduction:.1f}×",
                    f"{kept.min():.2f} / {np.median(kept):.2f} / {kept.max():.2f}",
                    np.count_nonzero(kept < 0.5),
                    f"{s['energy_before']:.1f} → {s['energy_after']:.1f}",
                    f"{s['internal_before']:.1f} → {s['internal_after']:.1f}",
                )
            )
    return markdown_table(header, "ll" + "r" * 13, rows)


def sliding_share(metrics: Mapping[tuple[str, str], Metrics]) -> str:
    """A sentence on how much of the reduction of the squared turning angles comes from sliding
    the points along their edges (alpha = 0) rather than from moving region vertices."""
    shares = [
        (m.turning_raw - m.turning_slid) / (m.turning_raw - m.turning_smooth)
        for m in metrics.values()
        if m.turning_raw > m.turning_smooth
    ]
    if not shares:
        return ""
    return (
        f"Sliding the contour points along their edges (α = 0, raw regions unchanged) gives "
        f"{100 * min(shares):.0f}–{100 * max(shares):.0f} % of the drop of Σθ² from the "
        "midpoint contour to the smooth one; "
        + (
            "the vertex moves of stage 3 give the rest.\n"
            if max(shares) <= 1
            else "the vertex moves of stage 3 give the rest where it is below 100 %, and add a "
            "little turning where it is above (they lower J, not Σθ²).\n"
        )
    )


TABLE_NOTES = """\
Columns: *regions* and *loops* as returned by stage 3 (regions smoothed, boundary curves of the
smooth regions); *vertices* in the raw (stage 2) and the smooth (stage 3) regions; *sym. diff.*:
the vertices in exactly one of the two, as a percentage of the raw region's vertices and of its
area (a third of the area of the faces around each vertex). *Σθ²*: sum over the boundary
polylines of the squared turning angles in radians (the angle between consecutive segments at
each polyline vertex, cyclically on closed loops, at the interior vertices of open chains;
repeated points merged) of the midpoint contour of the raw regions (every point at the middle of
its edge), of stage 3 with α = 0 (the raw regions kept, the points slid along their edges to
minimise I) and of stage 3 with default parameters; *reduction* = raw midpoint / smooth.
*Area kept*: per region, the area of the smooth region over that of the raw one (the regions
keep their ids); *regions below 50 %*: how many lost more than half of their area.
*J* = α I + (1 − α) E and *I* (Eq. 14 and 17) as stage 3 returns them, in its scale-free units
(lengths in mean edge lengths, areas in four mean vertex areas); "before" is the raw region with
its optimal contour, i.e. the α = 0 contour, not the midpoint one.
"""


# ---------------------------------------------------------------------------------- main


def main() -> int:
    """Write the table and render the figure; print their paths and seconds."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=IMAGES)
    parser.add_argument("--table", type=Path, default=REPO / "docs" / "stage3_smoothness.md")
    parser.add_argument("--size", type=int, default=460, help="pixels per picture")
    args = parser.parse_args()
    meshlab_featreg.load()
    args.out.mkdir(parents=True, exist_ok=True)

    start = time.perf_counter()
    results = [run_mesh(name) for name in MESHES]
    alpha = float(f"{results[0].result.params['alpha']:.6g}")
    metrics = {(r.name, kind): measure(r, kind, alpha) for r in results for kind in KINDS}
    table = smoothness_table(results, metrics)
    print(table)
    args.table.parent.mkdir(parents=True, exist_ok=True)
    args.table.write_text(
        "# Stage 3: how much smoother the feature-region boundaries get\n\n"
        "Written by `docs/figures/stage3_gallery.py`: stages 1 and 2 with default parameters, "
        f"then stage 3 on the raw regions with default parameters (α = {alpha:g}) and with "
        "α = 0, for each feature kind. The pictures are in "
        "[images/stage3_raw_vs_smooth.png](images/stage3_raw_vs_smooth.png).\n\n"
        + table
        + "\n\n"
        + TABLE_NOTES
        + "\n"
        + sliding_share(metrics)
    )
    print(f"\n{args.table} ({time.perf_counter() - start:.1f} s)")

    start = time.perf_counter()
    path = figure(results, metrics, args.out, args.size, args.size)
    print(f"{path} ({time.perf_counter() - start:.1f} s, {path.stat().st_size / 1e6:.2f} MB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
