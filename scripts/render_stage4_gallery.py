"""Render the stage 4 figure (feature curves, in the style of the paper's Fig. 8) into
docs/images/ and measure how well the curves of CAD parts follow their sharp creases.

- ``stage4_curves.png``: for the lion-head, the mannequin-devil, the man (upper half), the
  bunny and the CAD parts fandisk, anchor_dense and blade (a strip below the others), the smooth
  feature regions of stage 3 (convex light red, concave light blue, the colours cut exactly
  along the regions' contours) with the feature curves of stage 4 drawn over them: ridges (the
  curve layer of the convex regions) red, ravines (of the concave regions) blue; the CAD parts
  flat-shaded. Every stage runs with its default parameters, each kind on a fresh MeshSet
  (stage 4 reads the vertex quality stage 1 wrote for its kind).
- ``docs/stage4_crease_figures.md``: for the CAD parts, the sharp creases of the input (mesh
  edges whose faces' normals are more than ``CREASE_DEGREES`` apart) against the curves of both
  kinds: the share of the curve length within ``NEAR`` mean edge lengths of a crease and the
  share of the crease length within ``NEAR`` mean edge lengths of a curve (by kind as well, and
  at the tighter ``TOLERANCES``); then the region and curve counts of every registry mesh.

Run from the repository after ``make setup``: ``.venv/bin/python scripts/render_stage4_gallery.py``
(``--out DIR`` writes the picture elsewhere, ``--table FILE`` the Markdown file, ``--size N`` sets
the size of each picture).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from PIL import Image
from render_stage1_gallery import CONCAVE, CONVEX, REGISTRY, REPO, load_mesh
from render_stage2_gallery import VIEWS as STAGE2_VIEWS
from render_stage2_gallery import WIDE_MESHES, plural, stack
from render_stage3_gallery import (
    REGION,
    UPPER_PARTS,
    EdgeContour,
    chain_segments,
    cut_along,
    face_edges,
    kept_runs,
    layer_contour,
    quantized,
    upper_faces,
    vertex_areas,
)
from scipy.spatial import cKDTree

import meshlab_featreg
from meshlab_featreg.demo import smooth_feature_regions
from meshlab_featreg.render import View, render_grid, render_image

MESHES = ("lion-head", "mannequin-devil", "man", "bunny00", "fandisk", "anchor_dense", "blade")
CAD_MESHES = ("fandisk", "rotor", "blade", "anchor_dense", "couplingdown", "fandisk_large")
KINDS = ((CONVEX, "convex", "ridges"), (CONCAVE, "concave", "ravines"))

CREASE_DEGREES = 30.0  # an edge is a sharp crease if its faces' normals are further apart
NEAR = 2.0  # "near": within this many mean edge lengths
TOLERANCES = (0.25, 0.5, 1.0, 2.0)  # tighter tolerances too (edge lengths)
SAMPLE_STEP = 0.1  # curves and creases are measured at points this far apart (edge lengths)
TREE_STEP = 0.05  # the point clouds the distances are taken to (edge lengths)

GREY = np.array((208, 208, 212), dtype=float)
LINE = {
    CONVEX: np.array((215, 25, 25), dtype=float),  # ridges
    CONCAVE: np.array((25, 55, 215), dtype=float),
}  # ravines
LINE_WIDTH = 2.6

#: Views of stage 2 plus the CAD parts it does not show.
VIEWS: dict[str, View] = {
    **STAGE2_VIEWS,
    "anchor_dense": {"direction": (1.0, 0.8, 1.2), "up": (0, 1, 0)},
    "couplingdown": {"direction": (0.6, 1.0, 0.8), "up": (0, 0, 1)},
    "fandisk_large": STAGE2_VIEWS["fandisk"],
}


# ------------------------------------------------------------------------------ the pipeline


@dataclass
class KindCurves:
    """Stages 1-4 of one feature kind on one mesh."""

    region: np.ndarray  # smooth region id per vertex, -1 outside
    contour: EdgeContour | None  # the smooth regions' contour (stage 3 layer), None if none
    points: np.ndarray  # vertices of the curve layer (stage 4), (p, 3)
    edges: np.ndarray  # its edges, (e, 2)
    stats: dict  # what stage 4 returned (zeros when there is no region)
    regions: int  # smooth regions
    seconds: float

    @property
    def curves(self) -> int:
        return int(self.stats["curves"])

    @property
    def junctions(self) -> int:
        return int(self.stats["junctions"])

    def polylines(self) -> list[np.ndarray]:
        """The curves as point arrays in order, loops closed by repeating their first point."""
        chains, closed = chain_segments(len(self.points), self.edges)
        return [self.points[np.append(c, c[0]) if k else c] for c, k in zip(chains, closed)]

    def segments(self) -> np.ndarray:
        """The curve layer's edges as point pairs, (e, 2, 3)."""
        return self.points[self.edges].reshape(-1, 2, 3)


@dataclass
class MeshCurves:
    """Both kinds on one mesh."""

    name: str
    vertices: np.ndarray
    faces: np.ndarray
    kinds: dict[int, KindCurves] = field(default_factory=dict)


NO_CURVES = {"curves": 0, "junctions": 0, "total_length": 0.0, "regions": 0, "pruned_spurs": 0}


def run_kind(name: str, kind: int) -> KindCurves:
    """Stages 1, 2, 3 and 4 with default parameters for ``kind`` on a fresh MeshSet."""
    start = time.perf_counter()
    ms = load_mesh(name)
    n = ms.current_mesh().vertex_number()
    ms.compute_scalar_feature_weights_by_hinge_angle(feature_kind=kind)
    empty = KindCurves(
        np.full(n, -1, dtype=np.int64),
        None,
        np.zeros((0, 3)),
        np.zeros((0, 2), dtype=np.int64),
        dict(NO_CURVES, feature_kind=kind),
        0,
        0.0,
    )
    if np.ptp(ms.current_mesh().vertex_scalar_array()) == 0:  # nothing of this kind at all
        empty.seconds = time.perf_counter() - start
        return empty
    ms.compute_selection_raw_feature_regions()
    smooth = smooth_feature_regions(ms)  # the source mesh stays current
    if not np.any(smooth.region >= 0):
        empty.seconds = time.perf_counter() - start
        return empty
    m = ms.current_mesh()
    contour = layer_contour(m.vertex_matrix(), m.face_matrix(), smooth.region, smooth.boundaries)
    source = ms.current_mesh_id()
    stats = dict(ms.generate_feature_curves_by_skeleton())
    if ms.current_mesh_id() != source or int(stats["feature_kind"]) != kind:
        raise RuntimeError(f"{name}: stage 4 changed the current mesh or the kind")
    layer = ms.mesh(ms.mesh_number() - 1)
    points = np.array(layer.vertex_matrix(), dtype=float).reshape(-1, 3)
    edges = (
        np.array(layer.edge_matrix(), dtype=np.int64).reshape(-1, 2)
        if layer.edge_number()
        else np.zeros((0, 2), dtype=np.int64)
    )
    return KindCurves(
        smooth.region.copy(),
        contour,
        points,
        edges,
        stats,
        int(smooth.stats["regions"]),
        time.perf_counter() - start,
    )


def run_mesh(name: str) -> MeshCurves:
    """Both kinds on the registry mesh ``name``."""
    ms = load_mesh(name)
    m = ms.current_mesh()
    r = MeshCurves(name, m.vertex_matrix().copy(), m.face_matrix().copy())
    for kind, _, _ in KINDS:
        r.kinds[kind] = run_kind(name, kind)
    return r


# ---------------------------------------------------------------------------------- pictures


def _pixels(img: Image.Image) -> np.ndarray:
    return np.asarray(img, dtype=float) / 255.0


def _subset(
    vertices: np.ndarray, faces: np.ndarray, keep: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray]:
    """The faces ``keep`` (a mask, None: all) and the vertices they use."""
    f = faces if keep is None else faces[keep]
    used, f = np.unique(f, return_inverse=True)
    return vertices[used], f.reshape(-1, 3)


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
    v, f = _subset(r.vertices, r.faces, faces_kept)
    n_kept = len(v)
    shade = render_image(
        v, f, np.full((n_kept, 3), 200, dtype=np.uint8), background=(0, 0, 0), shading=shading, **common
    )
    lit = _pixels(shade)[..., :1] * (255.0 / 200.0)  # coverage x light intensity
    masks: dict[int, np.ndarray] = {}
    cover = None
    for kind, _, _ in KINDS:
        k = r.kinds[kind]
        if k.contour is None:
            continue
        cv, cf, side, origin = cut_along(r.vertices, r.faces, k.region >= 0, k.contour)
        keep = None if faces_kept is None else faces_kept[origin]
        cf = cf if keep is None else cf[keep]
        used, cf = np.unique(cf, return_inverse=True)
        colors = np.zeros((len(used), 3), dtype=np.uint8)
        colors[:, 2] = 255
        colors[side[used], 0] = 255
        px = _pixels(
            render_image(cv[used], cf.reshape(-1, 3), colors, background=(0, 0, 0), ambient=3.0, **common)
        )
        masks[kind] = px[..., 0]
        cover = px[..., 2]
    if cover is None:
        cover = _pixels(
            render_image(
                v, f, np.full((n_kept, 3), 255, dtype=np.uint8), background=(0, 0, 0), ambient=3.0, **common
            )
        )[..., 0]
    total = sum(masks.values()) if masks else np.zeros_like(cover)
    scale = np.where(total > cover, cover / np.maximum(total, 1e-9), 1.0)  # overlaps: a mix
    color = GREY * np.clip(cover - total * scale, 0.0, None)[..., None]
    for kind, mask in masks.items():
        color = color + REGION[kind].astype(float) * (mask * scale)[..., None]
    safe = np.maximum(cover, 1e-6)[..., None]
    out = lit * color / safe + 255.0 * (1.0 - cover[..., None])  # light x colour + background

    polylines, colors_l = [], []
    for kind, _, _ in KINDS:
        k = r.kinds[kind]
        on = _kept_curves(k, r, faces_kept)
        polylines += on
        colors_l += [(255, 0, 0) if kind == CONVEX else (0, 0, 255)] * len(on)
    if polylines:
        lines = _pixels(
            render_image(
                v,
                f,
                np.zeros((n_kept, 3), dtype=np.uint8),
                polylines=polylines,
                polyline_colors=colors_l,
                background=(0, 0, 0),
                line_width=line_width,
                **common,
            )
        )
        ridge, ravine = lines[..., 0], lines[..., 2]
        s = np.maximum(ridge + ravine, 1.0)
        ridge, ravine = ridge / s, ravine / s
        out = (
            out * (1.0 - ridge - ravine)[..., None]
            + LINE[CONVEX] * ridge[..., None]
            + LINE[CONCAVE] * ravine[..., None]
        )
    return Image.fromarray(np.clip(np.rint(out), 0, 255).astype(np.uint8), "RGB")


def _kept_curves(k: KindCurves, r: MeshCurves, faces_kept: np.ndarray | None) -> list[np.ndarray]:
    """The curves, cut where they leave the part of the mesh shown: a point is dropped when its
    nearest mesh vertex is on no kept face."""
    lines = k.polylines()
    if faces_kept is None or not lines:
        return lines
    shown = np.zeros(len(r.vertices), dtype=bool)
    shown[r.faces[faces_kept]] = True
    _, nearest = cKDTree(r.vertices).query(k.points)
    ok = shown[nearest]
    chains, closed = chain_segments(len(k.points), k.edges)
    return kept_runs(k.points, chains, closed, ok)


def caption(r: MeshCurves) -> str:
    cx, cc = r.kinds[CONVEX], r.kinds[CONCAVE]
    part = f" (upper {100 * UPPER_PARTS[r.name][1]:g} %)" if r.name in UPPER_PARTS else ""
    return (
        f"{r.name}{part}: {cx.curves} ridges / {cc.curves} ravines, "
        f"{plural(cx.junctions + cc.junctions, 'junction')}\n"
        f"{len(r.vertices)} vertices, {cx.regions} convex / {cc.regions} concave regions"
    )


def shading(name: str) -> str:
    """Flat shading for the CAD parts (smooth shading smears the fans of thin triangles along
    their creases), smooth for the others."""
    return "flat" if name in CAD_MESHES else "smooth"


def figure(results: Sequence[MeshCurves], out: Path, size: int, columns: int = 3) -> Path:
    """``stage4_curves.png``: regions and curves of both kinds on every mesh."""
    squares = [r for r in results if r.name not in WIDE_MESHES]
    strips = [r for r in results if r.name in WIDE_MESHES]
    path = out / "stage4_curves.png"
    with tempfile.TemporaryDirectory() as tmp:
        pictures = [
            curves_picture(r, VIEWS[r.name], (size, size), upper_faces(r), shading=shading(r.name))
            for r in squares
        ]
        parts = [
            render_grid(
                Path(tmp) / "grid.png",
                pictures,
                columns=columns,
                labels=[caption(r) for r in squares],
                font_size=18,
                title="Stage 4 feature curves, default parameters (omega = 0.9, "
                "min_spur_length = 3, spur_width_factor = 1, 30 smoothing "
                "sweeps) on the smooth regions of stage 3\nlight red: convex "
                "regions, light blue: concave regions; red curves: ridges, "
                "blue curves: ravines",
            )
        ]
        for k, r in enumerate(strips):
            picture = curves_picture(
                r, VIEWS[r.name], (columns * size, max(size // 3, 120)), shading=shading(r.name)
            )
            parts.append(
                render_grid(
                    Path(tmp) / f"strip{k}.png", [picture], columns=1, labels=[caption(r)], font_size=18
                )
            )
        stack(path, parts)
    return quantized(path)


# --------------------------------------------------------------------------- crease measure


def edge_lengths(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """The length of every edge of the mesh (once each)."""
    e = np.unique(np.sort(face_edges(faces).reshape(-1, 2), axis=1), axis=0)
    return np.linalg.norm(vertices[e[:, 0]] - vertices[e[:, 1]], axis=1)


def mean_edge_length(vertices: np.ndarray, faces: np.ndarray) -> float:
    return float(edge_lengths(vertices, faces).mean())


@dataclass
class Creases:
    """The sharp creases of a mesh: edges (pairs of vertex ids), their unsigned dihedral angle
    in degrees and whether they are convex; ``inconsistent`` counts the manifold edges whose two
    faces are oriented inconsistently (their angle is not meaningful)."""

    edges: np.ndarray
    degrees: np.ndarray
    convex: np.ndarray
    inconsistent: int


def sharp_creases(vertices: np.ndarray, faces: np.ndarray, threshold: float = CREASE_DEGREES) -> Creases:
    """The edges with exactly two faces whose unit normals are more than ``threshold`` degrees
    apart. Convex: the far corner of one face lies below the other face's plane, the normals
    pointing outwards (the signed volume decides which way that is)."""
    v = np.asarray(vertices, dtype=float)
    f = np.asarray(faces, dtype=np.int64)
    a, b, c = (v[f[:, i]] for i in range(3))
    normal = np.cross(b - a, c - a)
    volume = float(np.einsum("ij,ij->", a - v.mean(axis=0), np.cross(b - v.mean(axis=0), c - v.mean(axis=0))))
    normal *= -1.0 if volume < 0 else 1.0
    normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-300)
    directed = face_edges(f).reshape(-1, 2)  # (3m, 2): edge k of face k // 3
    opposite = f[:, [2, 0, 1]].reshape(-1)  # the corner not on that edge
    key = np.sort(directed, axis=1)
    code = key[:, 0] * len(v) + key[:, 1]
    order = np.argsort(code, kind="stable")
    code_sorted = code[order]
    unique, start, count = np.unique(code_sorted, return_index=True, return_counts=True)
    two = start[count == 2]
    i, j = order[two], order[two + 1]  # the two half-edges of each edge
    fi, fj = i // 3, j // 3
    consistent = directed[i, 0] == directed[j, 1]
    cos = np.clip(np.einsum("ij,ij->i", normal[fi], normal[fj]), -1.0, 1.0)
    degrees = np.degrees(np.arccos(cos))
    sharp = consistent & (degrees > threshold)
    far = v[opposite[j]] - v[directed[i, 0]]
    convex = np.einsum("ij,ij->i", far, normal[fi]) < 0
    return Creases(key[i][sharp], degrees[sharp], convex[sharp], int(np.count_nonzero(~consistent)))


def sample_segments(
    p0: np.ndarray, p1: np.ndarray, step: float, ends: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Points along segments at most ``step`` apart: the middles of equal pieces of each segment
    with the pieces' lengths as weights, or (``ends``) the pieces' ends as well (for the point
    clouds distances are taken to). Returns ``(points, weights)``."""
    p0 = np.asarray(p0, dtype=float).reshape(-1, 3)
    p1 = np.asarray(p1, dtype=float).reshape(-1, 3)
    length = np.linalg.norm(p1 - p0, axis=1)
    n = np.maximum(np.ceil(length / step), 1).astype(np.int64)
    k = n + 1 if ends else n
    seg = np.repeat(np.arange(len(p0)), k)
    local = np.arange(len(seg)) - np.repeat(np.cumsum(k) - k, k)
    t = local / np.repeat(n, k) if ends else (local + 0.5) / np.repeat(n, k)
    points = p0[seg] + (p1[seg] - p0[seg]) * t[:, None]
    return points, (length / n)[seg]


@dataclass
class Distances:
    """Samples of some segments (weights: the length each stands for) and their distance to
    other segments, both in mean edge lengths."""

    distance: np.ndarray
    weight: np.ndarray

    @property
    def length(self) -> float:
        return float(self.weight.sum())

    def near(self, tolerance: float = NEAR) -> float:
        """Percentage of the length within ``tolerance`` (NaN without segments)."""
        if self.weight.size == 0:
            return float("nan")
        return 100.0 * float(self.weight[self.distance <= tolerance].sum()) / self.length

    def mean(self) -> float:
        """Length-weighted mean distance (NaN without segments)."""
        if self.weight.size == 0:
            return float("nan")
        return float(np.average(self.distance, weights=self.weight))


def distances(p: np.ndarray, q: np.ndarray, h: float) -> Distances:
    """The segments ``p`` (e, 2, 3) sampled every ``SAMPLE_STEP`` h, and the distance from each
    sample to the segments ``q`` sampled every ``TREE_STEP`` h (infinite if there are none),
    lengths and distances divided by ``h``."""
    if len(p) == 0:
        return Distances(np.zeros(0), np.zeros(0))
    points, weights = sample_segments(p[:, 0], p[:, 1], SAMPLE_STEP * h)
    if len(q) == 0:
        return Distances(np.full(len(points), np.inf), weights / h)
    cloud, _ = sample_segments(q[:, 0], q[:, 1], TREE_STEP * h, ends=True)
    d, _ = cKDTree(cloud).query(points)
    return Distances(d / h, weights / h)


@dataclass
class CreaseRow:
    """The curves of both kinds of one mesh against its sharp creases."""

    name: str
    vertices: int
    h: float
    creases: Creases
    curve_to_crease: Distances  # both kinds against all creases
    crease_to_curve: Distances
    ridge_to_convex: Distances  # by kind
    convex_to_ridge: Distances
    ravine_to_concave: Distances
    concave_to_ravine: Distances
    ridges: int
    ravines: int
    edge_percentiles: tuple[float, float, float]  # 10th, 50th, 90th, in h
    region_area: tuple[float, float]  # % of the area in convex / concave regions
    concave_to_convex: Distances  # concave creases against convex ones


def crease_row(r: MeshCurves) -> CreaseRow:
    v, f = r.vertices, r.faces
    lengths = edge_lengths(v, f)
    h = float(lengths.mean())
    c = sharp_creases(v, f)
    q = v[c.edges].reshape(-1, 2, 3)
    qx, qc = q[c.convex], q[~c.convex]
    ridge, ravine = r.kinds[CONVEX].segments(), r.kinds[CONCAVE].segments()
    both = np.concatenate([ridge, ravine])
    area = vertex_areas(v, f)
    region_area = tuple(
        100.0 * float(area[r.kinds[k].region >= 0].sum()) / float(area.sum()) for k in (CONVEX, CONCAVE)
    )
    return CreaseRow(
        r.name,
        len(v),
        h,
        c,
        distances(both, q, h),
        distances(q, both, h),
        distances(ridge, qx, h),
        distances(qx, ridge, h),
        distances(ravine, qc, h),
        distances(qc, ravine, h),
        r.kinds[CONVEX].curves,
        r.kinds[CONCAVE].curves,
        tuple(float(x) / h for x in np.percentile(lengths, [10, 50, 90])),
        region_area,
        distances(qc, qx, h),
    )  # type: ignore[arg-type]


def _pct(x: float) -> str:
    return "–" if not np.isfinite(x) else f"{x:.1f}"


def crease_table(rows: Sequence[CreaseRow]) -> str:
    out = [
        "| mesh | vertices | crease length | curve length | % of curve near creases | "
        "% of crease covered | ridges | ravines |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for w in rows:
        out.append(
            f"| {w.name} | {w.vertices} | {w.crease_to_curve.length:.0f} | "
            f"{w.curve_to_crease.length:.0f} | {_pct(w.curve_to_crease.near())} | "
            f"{_pct(w.crease_to_curve.near())} | {w.ridges} | {w.ravines} |"
        )
    return "\n".join(out)


def crease_by_kind_table(rows: Sequence[CreaseRow]) -> str:
    out = [
        "| mesh | convex crease length | ridge length | % of ridges near convex creases | "
        "% of convex creases covered by ridges | concave crease length | ravine length | "
        "% of ravines near concave creases | % of concave creases covered by ravines |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for w in rows:
        out.append(
            f"| {w.name} | {w.convex_to_ridge.length:.0f} | {w.ridge_to_convex.length:.0f} "
            f"| {_pct(w.ridge_to_convex.near())} | {_pct(w.convex_to_ridge.near())} | "
            f"{w.concave_to_ravine.length:.0f} | {w.ravine_to_concave.length:.0f} | "
            f"{_pct(w.ravine_to_concave.near())} | {_pct(w.concave_to_ravine.near())} |"
        )
    return "\n".join(out)


def tolerance_table(rows: Sequence[CreaseRow]) -> str:
    """Both shares at every tolerance of ``TOLERANCES``, the mean distances and the spread of
    the edge lengths (what h stands for)."""
    tol = " / ".join(f"{t:g}" for t in TOLERANCES)
    out = [
        f"| mesh | edge length, 10th / 50th / 90th percentile (h) | % of curve near creases "
        f"at {tol} h | mean distance curve → crease (h) | % of crease covered at {tol} h | "
        "mean distance crease → curve (h) | % of the area in convex / concave regions | "
        "% of the concave creases within 1 h of a convex one |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for w in rows:
        near = " / ".join(f"{w.curve_to_crease.near(t):.0f}" for t in TOLERANCES)
        covered = " / ".join(f"{w.crease_to_curve.near(t):.0f}" for t in TOLERANCES)
        spread = " / ".join(f"{x:.2f}" for x in w.edge_percentiles)
        area = " / ".join(f"{x:.0f}" for x in w.region_area)
        out.append(
            f"| {w.name} | {spread} | {near} | {w.curve_to_crease.mean():.2f} | "
            f"{covered} | {w.crease_to_curve.mean():.2f} | {area} | "
            f"{_pct(w.concave_to_convex.near(1.0))} |"
        )
    return "\n".join(out)


def counts_table(results: Sequence[MeshCurves]) -> str:
    out = [
        "| mesh | vertices | smooth regions (convex / concave) | ridges / ravines | "
        "junctions (ridges / ravines) | spurs pruned (ridges / ravines) | curve length, mean "
        "edge lengths (ridges / ravines) | time, s (convex / concave) |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in results:
        cx, cc = r.kinds[CONVEX], r.kinds[CONCAVE]
        h = mean_edge_length(r.vertices, r.faces)

        def pair(key: str) -> str:
            return f"{int(cx.stats[key])} / {int(cc.stats[key])}"

        out.append(
            f"| {r.name} | {len(r.vertices)} | {cx.regions} / {cc.regions} | "
            f"{cx.curves} / {cc.curves} | {pair('junctions')} | {pair('pruned_spurs')} | "
            f"{float(cx.stats['total_length']) / h:.0f} / "
            f"{float(cc.stats['total_length']) / h:.0f} | "
            f"{cx.seconds:.2f} / {cc.seconds:.2f} |"
        )
    return "\n".join(out)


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

What the numbers and the pictures show. On the fandisk and the anchor_dense (regular
triangulations, h close to the median edge) the curves lie on the creases (mean distance below
0.2 h, 86-95 % within 0.5 h) and cover nearly all of them. On the anchor_dense, what is not
within 0.5 h are ridges that run inside a rounded edge, parallel to the creases that bound it
(the rim of the lug, the outer edge of the right plate), and ridges that cut the rounded corners
of the plates, from the corner to the nearest hole (a corner region's skeleton), across flat
faces. The blade's curves are longer than its creases because each rounded long edge is a
strip of narrow facets that stage 2 splits into several regions, each with its own ridge a
fraction of h from the next one. On the coarse parts the convex regions cover a large share of the
surface (the area column), and their skeletons cut across flat faces and cylinders: that is what the shares
at 0.5 h and the mean distances of the rotor and the couplingdown show, and what the 2 h shares
hide. On the fandisk_large (a noisy remeshing) most concave "creases" are the zigzag of the
triangulation beside convex ones (last column): they count against the concave coverage, and
they give short spurious ravines beside the ridges."""


# ---------------------------------------------------------------------------------- main


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=REPO / "docs" / "images")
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
        "Written by `scripts/render_stage4_gallery.py`: stages 1-4 with default parameters, "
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
