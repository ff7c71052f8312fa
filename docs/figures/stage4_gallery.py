"""Render the stage 4 figure (feature curves, in the style of the paper's Fig. 8) into
docs/images/ and measure how well the curves of CAD parts follow their sharp creases.

- ``stage4_curves.png``: for the lion-head, the mannequin-devil, the man (upper half), the
  bunny and the CAD parts fandisk, anchor_dense and blade (a strip below the others), the smooth
  feature regions of stage 3 (convex light red, concave light blue, the colours cut exactly
  along the regions' contours) with the feature curves of stage 4 drawn over them: ridges (the
  curve layer of the convex regions) red, ravines (of the concave regions) blue; the CAD parts
  flat-shaded. Every stage runs with its default parameters, each kind on a fresh MeshSet
  (:func:`meshlab_featreg.extract` of that kind alone).
- ``docs/stage4_crease_figures.md``: for the CAD parts, the sharp creases of the input (mesh
  edges whose faces' normals are more than ``CREASE_DEGREES`` apart) against the curves of both
  kinds: the share of the curve length within ``NEAR`` mean edge lengths of a crease and the
  share of the crease length within ``NEAR`` mean edge lengths of a curve (by kind as well, and
  at the tighter ``TOLERANCES``); then the region and curve counts of every registry mesh.

Run from the repository after ``make setup``: ``.venv/bin/python docs/figures/stage4_gallery.py``
(``--out DIR`` writes the picture elsewhere, ``--table FILE`` the Markdown file, ``--size N`` sets
the size of each picture).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from common import (
    CAD_MESHES,
    IMAGES,
    LIGHT_REGION,
    LIGHT_SURFACE,
    REGISTRY,
    REPO,
    VIEWS,
    grid_with_strips,
    markdown_table,
    plural,
    registry_path,
    shading,
    tile_size,
    upper_faces,
    upper_part_text,
)
from PIL import Image
from scipy.spatial import cKDTree

import meshlab_featreg
from meshlab_featreg import FeatureResult, KindResult
from meshlab_featreg.analysis import (
    SegmentDistances,
    SharpCreases,
    edge_lengths,
    mean_edge_length,
    polyline_segments,
    segment_distances,
    sharp_creases,
    submesh,
    vertex_areas,
)
from meshlab_featreg.contours import EdgeContour, contour_on_edges, cut_along, kept_runs
from meshlab_featreg.layers import NO_CURVE_STATS
from meshlab_featreg.names import KINDS
from meshlab_featreg.render import View, quantize_png, render_image

MESHES = ("lion-head", "mannequin-devil", "man", "bunny00", "fandisk", "anchor_dense", "blade")

CREASE_DEGREES = 30.0  # an edge is a sharp crease if its faces' normals are further apart
NEAR = 2.0  # "near": within this many mean edge lengths
TOLERANCES = (0.25, 0.5, 1.0, 2.0)  # tighter tolerances too (edge lengths)
SAMPLE_STEP = 0.1  # curves and creases are measured at points this far apart (edge lengths)
TREE_STEP = 0.05  # the point clouds the distances are taken to (edge lengths)

GREY = np.array(LIGHT_SURFACE, dtype=float)
REGION = {kind: np.array(color, dtype=float) for kind, color in LIGHT_REGION.items()}
LINE = {
    "convex": np.array((215, 25, 25), dtype=float),  # ridges
    "concave": np.array((25, 55, 215), dtype=float),  # ravines
}
LINE_WIDTH = 2.6


# ------------------------------------------------------------------------------ the pipeline


@dataclass
class MeshCurves:
    """Stages 1-4 with default parameters on one mesh, each kind by its own
    :func:`meshlab_featreg.extract` (a fresh MeshSet), and the seconds each took, loading the
    mesh included."""

    results: dict[str, FeatureResult]
    seconds: dict[str, float]

    @property
    def name(self) -> str:
        """The mesh's name."""
        return self.results["convex"].name

    @property
    def vertices(self) -> np.ndarray:
        """The mesh's vertices, (n, 3)."""
        return self.results["convex"].vertices

    @property
    def faces(self) -> np.ndarray:
        """The mesh's faces, (m, 3)."""
        return self.results["convex"].faces

    def kind(self, kind: str) -> KindResult:
        """The results of ``kind``."""
        return self.results[kind].by_kind[kind]

    def curve_stats(self, kind: str) -> dict:
        """What stage 4 returned for ``kind`` (zeros when it did not run: no region)."""
        return self.kind(kind).stats["curves"] or NO_CURVE_STATS

    def curve_count(self, kind: str) -> int:
        """The curves of ``kind``, as stage 4 counts them."""
        return int(self.curve_stats(kind)["curves"])

    def region_count(self, kind: str) -> int:
        """The smooth regions of ``kind``, as stage 3 counts them."""
        return int((self.kind(kind).stats["smooth_regions"] or {}).get("regions", 0))

    def segments(self, kind: str) -> np.ndarray:
        """The curves of ``kind`` as (e, 2, 3) segments."""
        return polyline_segments(self.kind(kind).curves)

    def contour(self, kind: str) -> EdgeContour | None:
        """The contour of the smooth regions of ``kind`` on the mesh's edges (None without a
        region)."""
        k = self.kind(kind)
        if not np.any(k.regions >= 0):
            return None
        return contour_on_edges(self.vertices, self.faces, k.regions, k.boundary_polylines())


def run_mesh(name: str) -> MeshCurves:
    """Both kinds on the registry mesh ``name``, each kind on its own."""
    results, seconds = {}, {}
    for kind in KINDS:
        start = time.perf_counter()
        results[kind] = meshlab_featreg.extract(registry_path(name), kinds=kind)
        seconds[kind] = time.perf_counter() - start
    return MeshCurves(results, seconds)


# ---------------------------------------------------------------------------------- pictures


def _pixels(img: Image.Image) -> np.ndarray:
    """The picture as floats in [0, 1], (h, w, 3)."""
    return np.asarray(img, dtype=float) / 255.0


def curves_picture(
    r: MeshCurves,
    view: View,
    size: tuple[int, int],
    faces_kept: np.ndarray | None = None,
    line_width: float = LINE_WIDTH,
    shading: str = "smooth",
) -> Image.Image:
    """Both kinds of smooth regions in their light colours, cut exactly along their contours,
    with the ridges and ravines drawn over them, ``size`` pixels.

    The two kinds' regions are cut along different contours, so the picture is composed of
    passes of one camera: the shaded grey surface; per kind a mask of its regions (its cut
    mesh, white inside and black outside, lit so strongly that the shading saturates), which
    also gives the surface's coverage of each pixel; and a mask of the curves (drawn with the
    depth test against the surface, on a black surface). Pixel = background where uncovered,
    else the grey surface's shading times the mix of grey and the region colours, then the
    curves on top."""
    common = dict(view=view, size=size, fit="tight", margin=0.04)
    v, f, _ = submesh(r.vertices, r.faces, faces_kept)
    shade = render_image(
        v, f, np.full((len(v), 3), 200, dtype=np.uint8), background=(0, 0, 0), shading=shading, **common
    )
    lit = _pixels(shade)[..., :1] * (255.0 / 200.0)  # coverage x light intensity
    masks, cover = _region_masks(r, faces_kept, common)
    if cover is None:
        white = np.full((len(v), 3), 255, dtype=np.uint8)
        cover = _pixels(render_image(v, f, white, background=(0, 0, 0), ambient=3.0, **common))[..., 0]
    total = sum(masks.values()) if masks else np.zeros_like(cover)
    scale = np.where(total > cover, cover / np.maximum(total, 1e-9), 1.0)  # overlaps: a mix
    color = GREY * np.clip(cover - total * scale, 0.0, None)[..., None]
    for kind, mask in masks.items():
        color = color + REGION[kind] * (mask * scale)[..., None]
    safe = np.maximum(cover, 1e-6)[..., None]
    out = lit * color / safe + 255.0 * (1.0 - cover[..., None])  # light x colour + background
    out = _with_curves(out, r, v, f, faces_kept, line_width, common)
    return Image.fromarray(np.clip(np.rint(out), 0, 255).astype(np.uint8), "RGB")


def _region_masks(
    r: MeshCurves, faces_kept: np.ndarray | None, common: dict
) -> tuple[dict[str, np.ndarray], np.ndarray | None]:
    """Per kind with regions, the mask of its regions in the picture (its cut mesh, white
    inside and black outside, saturated), and the surface's coverage of each pixel (None when
    no kind has a region)."""
    masks: dict[str, np.ndarray] = {}
    cover = None
    for kind in KINDS:
        contour = r.contour(kind)
        if contour is None:
            continue
        cv, cf, side, origin = cut_along(r.vertices, r.faces, r.kind(kind).regions >= 0, contour)
        cv, cf, used = submesh(cv, cf, None if faces_kept is None else faces_kept[origin])
        colors = np.zeros((len(used), 3), dtype=np.uint8)
        colors[:, 2] = 255
        colors[side[used], 0] = 255
        px = _pixels(render_image(cv, cf, colors, background=(0, 0, 0), ambient=3.0, **common))
        masks[kind] = px[..., 0]
        cover = px[..., 2]
    return masks, cover


def _with_curves(
    out: np.ndarray,
    r: MeshCurves,
    v: np.ndarray,
    f: np.ndarray,
    faces_kept: np.ndarray | None,
    line_width: float,
    common: dict,
) -> np.ndarray:
    """The picture ``out`` with the ridges and ravines over it: a mask of the curves drawn
    with the depth test against the surface (``v``, ``f``: the faces shown), on a black
    surface, in their colours where they cover a pixel."""
    polylines, colors = [], []
    for kind in KINDS:
        on = _kept_curves(r.kind(kind), r, faces_kept)
        polylines += on
        colors += [(255, 0, 0) if kind == "convex" else (0, 0, 255)] * len(on)
    if not polylines:
        return out
    black = np.zeros((len(v), 3), dtype=np.uint8)
    lines = _pixels(
        render_image(
            v,
            f,
            black,
            polylines=polylines,
            polyline_colors=colors,
            background=(0, 0, 0),
            line_width=line_width,
            **common,
        )
    )
    ridge, ravine = lines[..., 0], lines[..., 2]
    s = np.maximum(ridge + ravine, 1.0)
    ridge, ravine = ridge / s, ravine / s
    return (
        out * (1.0 - ridge - ravine)[..., None]
        + LINE["convex"] * ridge[..., None]
        + LINE["concave"] * ravine[..., None]
    )


def _kept_curves(k: KindResult, r: MeshCurves, faces_kept: np.ndarray | None) -> list[np.ndarray]:
    """The curves, cut where they leave the part of the mesh shown: a point is dropped when its
    nearest mesh vertex is on no kept face."""
    if faces_kept is None or not k.curves:
        return k.curves
    curves = k.curve_polylines()
    points = np.concatenate([c.points for c in curves])
    ends = np.cumsum([len(c.points) for c in curves])
    chains = [np.arange(e - len(c.points), e) for c, e in zip(curves, ends)]
    shown = np.zeros(len(r.vertices), dtype=bool)
    shown[r.faces[faces_kept]] = True
    _, nearest = cKDTree(r.vertices).query(points)
    return kept_runs(points, chains, [c.closed for c in curves], shown[nearest])


def caption(r: MeshCurves) -> str:
    """The mesh, its curves, junctions, vertices and regions of each kind."""
    junctions = sum(int(r.curve_stats(kind)["junctions"]) for kind in KINDS)
    return (
        f"{r.name}{upper_part_text(r.name)}: {r.curve_count('convex')} ridges / "
        f"{r.curve_count('concave')} ravines, {plural(junctions, 'junction')}\n"
        f"{len(r.vertices)} vertices, {r.region_count('convex')} convex / "
        f"{r.region_count('concave')} concave regions"
    )


def figure(results: Sequence[MeshCurves], out: Path, size: int, columns: int = 3) -> Path:
    """``stage4_curves.png``: regions and curves of both kinds on every mesh."""
    cells = [
        (
            r.name,
            curves_picture(
                r,
                VIEWS[r.name],
                tile_size(r.name, size, columns),
                upper_faces(r.name, r.vertices, r.faces),
                shading=shading(r.name),
            ),
            caption(r),
        )
        for r in results
    ]
    title = (
        "Stage 4 feature curves, default parameters (omega = 0.9, "
        "min_spur_length = 3, spur_width_factor = 2, min_curve_length = 5, "
        "min_curve_aspect = 2.5, 30 smoothing sweeps)\non the smooth regions of stage 3; "
        "light red: convex regions, light blue: concave regions; red curves: ridges, "
        "blue curves: ravines"
    )
    return quantize_png(grid_with_strips(out / "stage4_curves.png", cells, columns, title, font_size=18))


# --------------------------------------------------------------------------- crease measure


@dataclass
class CreaseRow:
    """The curves of both kinds of one mesh against its sharp creases (distances in mean edge
    lengths h)."""

    name: str
    vertices: int
    h: float
    creases: SharpCreases
    curve_to_crease: SegmentDistances  # both kinds against all creases
    crease_to_curve: SegmentDistances
    ridge_to_convex: SegmentDistances  # by kind
    convex_to_ridge: SegmentDistances
    ravine_to_concave: SegmentDistances
    concave_to_ravine: SegmentDistances
    ridges: int
    ravines: int
    edge_percentiles: tuple[float, float, float]  # 10th, 50th, 90th, in h
    region_area: tuple[float, float]  # % of the area in convex / concave regions
    concave_to_convex: SegmentDistances  # concave creases against convex ones


def crease_row(r: MeshCurves) -> CreaseRow:
    """The :class:`CreaseRow` of one mesh."""
    v, f = r.vertices, r.faces
    lengths = edge_lengths(v, f)
    h = float(lengths.mean())
    c = sharp_creases(v, f, CREASE_DEGREES)
    q = c.segments(v)
    qx, qc = q[c.convex], q[~c.convex]
    ridge, ravine = r.segments("convex"), r.segments("concave")
    both = np.concatenate([ridge, ravine])
    area = vertex_areas(v, f)
    region_area = tuple(100.0 * float(area[r.kind(k).regions >= 0].sum()) / float(area.sum()) for k in KINDS)

    def distances(p: np.ndarray, q: np.ndarray) -> SegmentDistances:
        """:func:`segment_distances` in mean edge lengths, at this measure's steps."""
        return segment_distances(p, q, h, SAMPLE_STEP, TREE_STEP)

    return CreaseRow(
        r.name,
        len(v),
        h,
        c,
        distances(both, q),
        distances(q, both),
        distances(ridge, qx),
        distances(qx, ridge),
        distances(ravine, qc),
        distances(qc, ravine),
        r.curve_count("convex"),
        r.curve_count("concave"),
        tuple(float(x) / h for x in np.percentile(lengths, [10, 50, 90])),
        region_area,
        distances(qc, qx),
    )  # type: ignore[arg-type]


def _pct(x: float) -> str:
    """A percentage with one decimal, or a dash for NaN."""
    return "–" if not np.isfinite(x) else f"{x:.1f}"


def crease_table(rows: Sequence[CreaseRow]) -> str:
    """Markdown table: crease and curve lengths and the two shares at ``NEAR``, per mesh."""
    header = (
        "mesh",
        "vertices",
        "crease length",
        "curve length",
        "% of curve near creases",
        "% of crease covered",
        "ridges",
        "ravines",
    )
    cells = [
        (
            w.name,
            w.vertices,
            f"{w.crease_to_curve.length:.0f}",
            f"{w.curve_to_crease.length:.0f}",
            _pct(w.curve_to_crease.near(NEAR)),
            _pct(w.crease_to_curve.near(NEAR)),
            w.ridges,
            w.ravines,
        )
        for w in rows
    ]
    return markdown_table(header, "l" + "r" * 7, cells)


def crease_by_kind_table(rows: Sequence[CreaseRow]) -> str:
    """Markdown table: the shares at ``NEAR`` by kind (ridges against convex creases, ravines
    against concave ones)."""
    header = (
        "mesh",
        "convex crease length",
        "ridge length",
        "% of ridges near convex creases",
        "% of convex creases covered by ridges",
        "concave crease length",
        "ravine length",
        "% of ravines near concave creases",
        "% of concave creases covered by ravines",
    )
    cells = [
        (
            w.name,
            f"{w.convex_to_ridge.length:.0f}",
            f"{w.ridge_to_convex.length:.0f}",
            _pct(w.ridge_to_convex.near(NEAR)),
            _pct(w.convex_to_ridge.near(NEAR)),
            f"{w.concave_to_ravine.length:.0f}",
            f"{w.ravine_to_concave.length:.0f}",
            _pct(w.ravine_to_concave.near(NEAR)),
            _pct(w.concave_to_ravine.near(NEAR)),
        )
        for w in rows
    ]
    return markdown_table(header, "l" + "r" * 8, cells)


def tolerance_table(rows: Sequence[CreaseRow]) -> str:
    """Both shares at every tolerance of ``TOLERANCES``, the mean distances and the spread of
    the edge lengths (what h stands for)."""
    tol = " / ".join(f"{t:g}" for t in TOLERANCES)
    header = (
        "mesh",
        "edge length, 10th / 50th / 90th percentile (h)",
        f"% of curve near creases at {tol} h",
        "mean distance curve → crease (h)",
        f"% of crease covered at {tol} h",
        "mean distance crease → curve (h)",
        "% of the area in convex / concave regions",
        "% of the concave creases within 1 h of a convex one",
    )
    cells = [
        (
            w.name,
            " / ".join(f"{x:.2f}" for x in w.edge_percentiles),
            " / ".join(f"{w.curve_to_crease.near(t):.0f}" for t in TOLERANCES),
            f"{w.curve_to_crease.mean():.2f}",
            " / ".join(f"{w.crease_to_curve.near(t):.0f}" for t in TOLERANCES),
            f"{w.crease_to_curve.mean():.2f}",
            " / ".join(f"{x:.0f}" for x in w.region_area),
            _pct(w.concave_to_convex.near(1.0)),
        )
        for w in rows
    ]
    return markdown_table(header, "l" + "r" * 7, cells)


def counts_table(results: Sequence[MeshCurves]) -> str:
    """Markdown table: regions, curves, junctions, spurs, curve length and seconds per kind of
    every mesh."""
    header = (
        "mesh",
        "vertices",
        "smooth regions (convex / concave)",
        "ridges / ravines",
        "junctions (ridges / ravines)",
        "spurs pruned (ridges / ravines)",
        "curve length, mean edge lengths (ridges / ravines)",
        "time, s (convex / concave)",
    )
    cells = []
    for r in results:
        stats = [r.curve_stats(kind) for kind in KINDS]
        h = mean_edge_length(r.vertices, r.faces)

        def pair(values: Sequence[object], spec: str = "") -> str:
            """The convex and the concave value, formatted by ``spec``."""
            return " / ".join(format(x, spec) for x in values)

        cells.append(
            (
                r.name,
                len(r.vertices),
                pair([r.region_count(kind) for kind in KINDS]),
                pair([r.curve_count(kind) for kind in KINDS]),
                pair([int(s["junctions"]) for s in stats]),
                pair([int(s["pruned_spurs"]) for s in stats]),
                pair([float(s["total_length"]) / h for s in stats], ".0f"),
                pair([r.seconds[kind] for kind in KINDS], ".2f"),
            )
        )
    return markdown_table(header, "l" + "r" * 7, cells)


NOTES = f"""\
**Measure.** The sharp creases of the input are its edges with exactly two faces whose unit
normals are more than {CREASE_DEGREES:g}° apart (the unsigned dihedral angle; the two faces
oriented consistently); an edge is a convex crease when the far corner of one face lies below
the plane of the other, the normals pointing outwards. Lengths are in mean edge lengths h of the
mesh. *Curve length* is the total length of the ridge and the ravine layers of stage 4.
*% of curve near creases*: the curve segments are sampled every {SAMPLE_STEP:g} h (the middles of
equal pieces, weighted by their length); a sample is near when the crease edges, sampled every
{TREE_STEP:g} h (k-d tree), have a point within {NEAR:g} h of it; the share of the curve length
that is near. *% of crease covered*: the same with the roles swapped (crease edges sampled every
{SAMPLE_STEP:g} h, distances to the curves sampled every {TREE_STEP:g} h). A curve that follows a
crease is within a fraction of h of it (stage 4's points stay in the star of their skeleton
vertex), so {NEAR:g} h is a generous tolerance (see the tighter ones below); the point
clouds overestimate distances by at most {TREE_STEP / 2:g} h. The first measure is high when the
curves are made of creases, the second when every crease has a curve; creases that are not
features of the part (e.g. a fan of long thin triangles on a flat face, a smooth fillet or
cylinder tessellated coarsely enough that its edges bend by more than {CREASE_DEGREES:g}°) count
as creases all the same."""


TOLERANCE_NOTES = """\
Both shares again at tolerances of a quarter, a half, one and two mean edge lengths h, with the
length-weighted mean distances. h is a mean: on the coarse CAD meshes (rotor, couplingdown) the
long thin triangles of flat faces and cylinders make it several times the shorter edges (the
edge-length percentiles, in h), and every point of a small face is within 2 h of its border, so
at 2 h the first share says little there. A curve that follows a crease stays within about half
an edge length of it; the shares at 0.5 h and the mean distances separate the curves that
follow the creases from those that run beside or across them.

What the numbers and the pictures show. The fandisk, anchor_dense, blade and fandisk_large have
exactly flat faces, so stage 1 measures them with Eq. 1 (eq1_on_clean_cad). On the fandisk (a
regular triangulation, h close to the median edge) the curves lie on the creases (98 % within
0.5 h, all within 1 h) and cover all of them within 2 h. On the anchor_dense the curves lie on
creases (93 % within 0.5 h, all within 1 h) and cover all of the convex ones and 96 % of the
concave ones. The blade's two regions, one per long edge, give one ridge each, on its creases
(mean distance 0.01 h; each ridge covers both rims of its edge, which lie within 2 h of each
other). Where a skeleton runs along sharp crease edges, stage 4's smoothing leaves its points on
them (docs/design.md), hence the shares at 0.25 h. The rotor and the couplingdown are coarse CAD
tessellations (faceted cylinders, no vertex inside a flat face): `extract` runs them on a copy
with their long edges split (docs/design.md#coarse-cad-tessellations), whose flat vertices give
Eq. 1 again, and their curves lie on the creases (all within 0.25 h) and cover them (rotor all,
couplingdown 99 % within 0.25 h). The couplingdown's 59 ridges include its creases of 30-45
degrees, which count as creases here. On the fandisk_large (a remeshing with a zigzag
triangulation) most concave "creases" are the zigzag of the triangulation beside convex ones
(last column): they count against the concave coverage (57 %), while its 4 ravines are those of
the fandisk, all on concave creases."""


# ---------------------------------------------------------------------------------- main


def main() -> int:
    """Run every registry mesh, write the tables and render the figure; print them and the
    seconds."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=IMAGES)
    parser.add_argument("--table", type=Path, default=REPO / "docs" / "stage4_crease_figures.md")
    parser.add_argument("--size", type=int, default=560, help="pixels per picture")
    parser.add_argument(
        "--meshes", nargs="+", default=list(MESHES), help="meshes of the picture (default: %(default)s)"
    )
    args = parser.parse_args()
    meshlab_featreg.load()
    args.out.mkdir(parents=True, exist_ok=True)
    overall = time.perf_counter()

    start = time.perf_counter()
    names = sorted(p.stem for p in REGISTRY.glob("*.off"))
    results = {name: run_mesh(name) for name in names}
    print(f"stages 1-4 on {len(names)} meshes, both kinds: {time.perf_counter() - start:.1f} s")

    start = time.perf_counter()
    rows = [crease_row(results[n]) for n in CAD_MESHES if n in results]
    crease = crease_table(rows)
    by_kind = crease_by_kind_table(rows)
    tolerances = tolerance_table(rows)
    counts = counts_table([results[n] for n in names])
    print(crease + "\n\n" + by_kind + "\n\n" + tolerances + "\n\n" + counts)
    for w in rows:
        if w.creases.inconsistent:
            print(
                f"warning: {w.name}: {w.creases.inconsistent} edges with inconsistently "
                "oriented faces (not counted as creases)"
            )
    args.table.parent.mkdir(parents=True, exist_ok=True)
    args.table.write_text(
        "# Stage 4: feature curves against the sharp creases of CAD parts\n\n"
        "Written by `docs/figures/stage4_gallery.py`: stages 1-4 with default parameters, "
        "each kind on a fresh MeshSet (ridges: the curve layer of the convex regions, ravines: "
        "of the concave ones). The pictures are in "
        "[images/stage4_curves.png](images/stage4_curves.png).\n\n"
        f"## Curves near creases (dihedral angle > {CREASE_DEGREES:g}°, within {NEAR:g} mean "
        "edge lengths)\n\n" + crease + "\n\nBy kind: ridges against the convex creases, ravines "
        "against the concave ones.\n\n" + by_kind + "\n\n" + NOTES + "\n\n"
        "## Tighter tolerances\n\n" + tolerances + "\n\n" + TOLERANCE_NOTES + "\n\n"
        "## Regions and curves on every registry mesh\n\n" + counts + "\n\n"
        "*Smooth regions*: as stage 3 returns them (a kind with no raw region, e.g. the "
        "blade's concave one, has no smooth region and no curve); *junctions*, *spurs pruned* "
        "and the *curve length* as stage 4 returns them; *time*: stages 1-4 of that kind, "
        "loading the mesh included.\n"
    )
    print(f"\n{args.table} ({time.perf_counter() - start:.1f} s)")

    start = time.perf_counter()
    path = figure([results[n] for n in args.meshes], args.out, args.size)
    print(f"{path} ({time.perf_counter() - start:.1f} s, {path.stat().st_size / 1e6:.2f} MB)")
    print(f"total {time.perf_counter() - overall:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
