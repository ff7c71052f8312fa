"""Render the stage 3 figure (raw against smooth feature-region boundaries, in the style of the
paper's Fig. 4 and Fig. 6) into docs/images/ and tabulate how much smoother the boundaries get.

- ``stage3_raw_vs_smooth.png``: for the lion-head, the mannequin-devil, the fandisk and the man,
  convex (light red) and concave (light blue) regions. "Raw" pictures show the raw region of
  stage 2 bounded by its midpoint contour (every point at the middle of its edge, the boundary
  a level-set method draws); "smooth" pictures show the region of stage 3 with default
  parameters bounded by its optimised contour (the boundary layer the filter adds); the
  colours end exactly at the drawn contour (faces are cut along it). Close-ups (``CLOSE_UPS``:
  the lion's eyes, mouth and jaw, the man's chest and face) add the mesh edges and show, on
  top of the raw region, the contour of stage 3 with alpha = 0 as well (the same region, the
  points slid along their edges to minimise the internal energy) and, under the smooth
  contour, the raw midpoint contour for reference.

It prints a Markdown table per mesh and kind (regions, loops, vertices raw -> smooth, symmetric
difference, sum of squared turning angles of the boundaries, J and I before and after) and
writes it to ``docs/stage3_smoothness.md``.

Run from the repository after ``make setup``: ``.venv/bin/python scripts/render_stage3_gallery.py``
(``--out DIR`` writes the picture elsewhere, ``--table FILE`` the table, ``--size N`` sets the
size of each picture).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pymeshlab
from PIL import Image
from render_stage1_gallery import CONCAVE, CONVEX, REPO
from render_stage2_gallery import VIEWS, load_mesh, stack

import meshlab_featreg
from meshlab_featreg.demo import Boundary, smooth_feature_regions
from meshlab_featreg.render import View, render_grid, render_image, resolve_camera

MESHES = ("lion-head", "mannequin-devil", "fandisk", "man")
KINDS = ((CONVEX, "convex"), (CONCAVE, "concave"))

GREY = np.array((208, 208, 212), dtype=np.uint8)
REGION = {
    CONVEX: np.array((246, 170, 160), dtype=np.uint8),
    CONCAVE: np.array((165, 195, 245), dtype=np.uint8),
}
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
    kind: int
    title: str
    center: tuple[float, float, float]
    half_size: float
    view: View
    depth: float = 2.0


_LION = VIEWS["lion-head"]
CLOSE_UPS: tuple[CloseUp, ...] = (
    CloseUp("lion-head", CONVEX, "eye", (0.109, 0.375, 0.48), 0.04, _LION),
    CloseUp("lion-head", CONCAVE, "eye", (0.109, 0.375, 0.48), 0.04, _LION),
    CloseUp(
        "lion-head",
        CONVEX,
        "mouth",
        (0.165, 0.22, 0.635),
        0.05,
        {"direction": (-0.3, -0.1, 1.0), "up": (0, 1, 0)},
    ),
    CloseUp("lion-head", CONCAVE, "jaw", (0.165, 0.206, 0.195), 0.06, _LION),
    CloseUp("man", CONCAVE, "chest", (0.15, 0.07, 0.655), 0.05, VIEWS["man"]),
    CloseUp("man", CONCAVE, "face", (0.16, 0.07, 0.80), 0.035, VIEWS["man"]),
)
#: Tall meshes shown in part in the overview: (up axis, fraction of the extent from the top).
UPPER_PARTS: dict[str, tuple[int, float]] = {"man": (2, 0.5)}


# ------------------------------------------------------------------------ contours on edges


@dataclass
class EdgeContour:
    """Polylines whose points lie on mesh edges: point k is
    ``t[k] * V[inner[k]] + (1 - t[k]) * V[outer[k]]`` (``inner`` in the region, ``outer``
    outside); ``chains`` lists the points of each polyline in order, ``closed`` whether it is a
    loop."""

    inner: np.ndarray
    outer: np.ndarray
    t: np.ndarray
    chains: list[np.ndarray] = field(default_factory=list)
    closed: list[bool] = field(default_factory=list)

    def points(self, vertices: np.ndarray) -> np.ndarray:
        """Positions of all points, (p, 3)."""
        t = self.t[:, None]
        return t * vertices[self.inner] + (1.0 - t) * vertices[self.outer]

    def polylines(self, vertices: np.ndarray) -> list[tuple[np.ndarray, bool]]:
        """``(points in order, closed)`` per polyline."""
        p = self.points(vertices)
        return [(p[c], bool(k)) for c, k in zip(self.chains, self.closed)]

    def drawn(self, vertices: np.ndarray, keep: np.ndarray | None = None) -> list[np.ndarray]:
        """The polylines as point arrays to draw (loops closed by repeating their first point),
        restricted to the points whose edge has both ends in ``keep`` (default: all): a
        polyline is cut where a point is dropped, so what remains lies on the faces whose
        vertices are all kept."""
        p = self.points(vertices)
        ok = np.ones(len(p), dtype=bool) if keep is None else keep[self.inner] & keep[self.outer]
        return kept_runs(p, self.chains, self.closed, ok)


def kept_runs(points: np.ndarray, chains, closed, ok: np.ndarray) -> list[np.ndarray]:
    """Polylines (index chains into ``points``, closed or not) cut where a point is not ``ok``:
    the runs of two or more kept points, loops that keep every point closed by repeating their
    first point."""
    out = []
    for chain, is_closed in zip(chains, closed):
        c = np.asarray(chain, dtype=np.int64)
        if is_closed and len(c) > 1:
            if ok[c].all():
                out.append(points[np.append(c, c[0])])
                continue
            c = np.roll(c, -int(np.argmin(ok[c])))  # start at a dropped point: no run wraps
        run: list[int] = []
        for i in c:
            if ok[i]:
                run.append(int(i))
                continue
            if len(run) > 1:
                out.append(points[run])
            run = []
        if len(run) > 1:
            out.append(points[run])
    return out


def face_edges(faces: np.ndarray) -> np.ndarray:
    """The edges of every face in order (01, 12, 20), shape (m, 3, 2)."""
    f = np.asarray(faces, dtype=np.int64)
    return np.stack([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]], axis=1)


def chain_segments(n_points: int, segments: np.ndarray) -> tuple[list[np.ndarray], list[bool]]:
    """Join segments (pairs of point ids, every point in at most two) into polylines: open
    chains from their ends first, then closed loops."""
    neighbours: list[list[int]] = [[] for _ in range(n_points)]
    for a, b in np.asarray(segments, dtype=np.int64).reshape(-1, 2):
        if a != b:
            neighbours[a].append(int(b))
            neighbours[b].append(int(a))
    seen = np.zeros(n_points, dtype=bool)
    chains: list[np.ndarray] = []
    closed: list[bool] = []
    ends = [i for i in range(n_points) if len(neighbours[i]) != 2]
    for start in ends + list(range(n_points)):
        if seen[start]:
            continue
        chain = [start]
        seen[start] = True
        while True:
            nxt = [q for q in neighbours[chain[-1]] if not seen[q]]
            if not nxt:
                break
            chain.append(nxt[0])
            seen[nxt[0]] = True
        chains.append(np.array(chain, dtype=np.int64))
        closed.append(len(chain) > 2 and chain[0] in neighbours[chain[-1]])
    return chains, closed


def midpoint_contour(faces: np.ndarray, inside: np.ndarray) -> EdgeContour:
    """The contour of the vertex set ``inside`` with every point at the middle of its edge: in
    each face with vertices on both sides, the segment joining the midpoints of its two edges
    that have one end inside and one outside."""
    e = face_edges(faces)
    s = inside[e]  # (m, 3, 2)
    mixed = s[..., 0] != s[..., 1]  # (m, 3)
    key = np.sort(e, axis=2)
    n = int(np.max(faces)) + 1
    code = key[..., 0] * n + key[..., 1]
    unique, index = np.unique(code[mixed], return_inverse=True)
    a, b = unique // n, unique % n
    inner = np.where(inside[a], a, b)
    outer = np.where(inside[a], b, a)
    point = np.full(mixed.shape, -1, dtype=np.int64)
    point[mixed] = index
    rows = np.flatnonzero(mixed.any(axis=1))
    seg = np.sort(point[rows], axis=1)[:, 1:]  # the two mixed edges of each face
    chains, closed = chain_segments(len(unique), seg)
    return EdgeContour(inner, outer, np.full(len(unique), 0.5), chains, closed)


def layer_contour(
    vertices: np.ndarray, faces: np.ndarray, region: np.ndarray, boundaries: Sequence[Boundary]
) -> EdgeContour:
    """The boundary polylines of a stage 3 layer as an :class:`EdgeContour` of the mesh: each
    point is matched to the edge it lies on among the edges leaving its region (``region``:
    the smooth region of each vertex, -1 outside)."""
    e = face_edges(faces).reshape(-1, 2)
    e = np.unique(np.sort(e, axis=1), axis=0)
    inside = region >= 0
    e = e[inside[e[:, 0]] != inside[e[:, 1]]]
    inner = np.where(inside[e[:, 0]], e[:, 0], e[:, 1])
    outer = np.where(inside[e[:, 0]], e[:, 1], e[:, 0])
    by_region: dict[int, np.ndarray] = {}
    for r in np.unique(region[inner]):
        by_region[int(r)] = np.flatnonzero(region[inner] == r)
    scale = float(np.linalg.norm(np.ptp(vertices, axis=0)))
    ins, outs, ts, chains, closed = [], [], [], [], []
    count = 0
    worst = 0.0
    for b in boundaries:
        cand = by_region.get(b.region)
        if cand is None or len(b.points) == 0:
            raise ValueError(f"boundary of region {b.region} matches no edge of the region")
        A, B = vertices[inner[cand]], vertices[outer[cand]]
        d = A - B
        dd = np.maximum((d * d).sum(axis=1), 1e-300)
        best = np.empty(len(b.points), dtype=np.int64)
        best_t = np.empty(len(b.points))
        for lo in range(0, len(b.points), 256):
            p = b.points[lo : lo + 256]
            t = np.clip(np.einsum("pcj,cj->pc", p[:, None, :] - B[None], d) / dd, 0.0, 1.0)
            q = B[None] + t[..., None] * d[None]
            dist = ((p[:, None, :] - q) ** 2).sum(axis=2)
            k = np.argmin(dist, axis=1)
            best[lo : lo + 256] = k
            best_t[lo : lo + 256] = t[np.arange(len(p)), k]
            worst = max(worst, float(np.sqrt(dist[np.arange(len(p)), k].max())))
        ins.append(inner[cand][best])
        outs.append(outer[cand][best])
        ts.append(best_t)
        chains.append(np.arange(count, count + len(b.points)))
        closed.append(b.closed)
        count += len(b.points)
    if worst > 1e-7 * scale:
        raise ValueError(f"a boundary point lies {worst:.3g} away from every region edge")
    if not chains:
        z = np.zeros(0, dtype=np.int64)
        return EdgeContour(z, z, np.zeros(0))
    return EdgeContour(np.concatenate(ins), np.concatenate(outs), np.concatenate(ts), chains, closed)


def squared_turning(polylines: Sequence[tuple[np.ndarray, bool]]) -> float:
    """Sum of squared turning angles (radians) of polylines: the angle between consecutive
    segments at each vertex, cyclically for closed loops and at the interior vertices of open
    chains. Repeated points (a contour through a mesh vertex) are merged first."""
    total = 0.0
    for points, closed in polylines:
        p = np.asarray(points, dtype=float)
        if len(p) < 2:
            continue
        tol = 1e-9 * max(float(np.ptp(p, axis=0).max()), 1e-300)
        keep = np.ones(len(p), dtype=bool)
        keep[1:] = np.linalg.norm(np.diff(p, axis=0), axis=1) > tol
        p = p[keep]
        if closed and len(p) > 1 and np.linalg.norm(p[0] - p[-1]) <= tol:
            p = p[:-1]
        if closed and len(p) >= 3:
            u = np.roll(p, -1, axis=0) - p  # segment leaving each vertex
            w = p - np.roll(p, 1, axis=0)  # segment arriving at it
        elif len(p) >= 3:
            u, w = p[2:] - p[1:-1], p[1:-1] - p[:-2]
        else:
            continue
        cross = np.linalg.norm(np.cross(w, u), axis=1)
        total += float((np.arctan2(cross, (w * u).sum(axis=1)) ** 2).sum())
    return total


def cut_along(
    vertices: np.ndarray, faces: np.ndarray, inside: np.ndarray, contour: EdgeContour
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The mesh cut along a contour of ``inside``, for pictures whose colours end exactly at
    the contour: every face with vertices on both sides is split at the contour's points on its
    two edges into a triangle and a quadrilateral (two triangles); the points get one copy per
    side. Edges the contour misses are cut at their middle.

    Returns ``(vertices, faces, side, origin)``: side = inside flag of each new vertex, origin
    = the face of the input each new face comes from."""
    v = np.asarray(vertices, dtype=float)
    f = np.asarray(faces, dtype=np.int64)
    n = len(v)
    s = inside[f]
    odd = (s != np.roll(s, -1, axis=1)) & (s != np.roll(s, 1, axis=1))  # (m, 3)
    mixed = np.flatnonzero(odd.any(axis=1))
    plain = np.flatnonzero(~odd.any(axis=1))
    k = np.argmax(odd[mixed], axis=1)
    rot = f[mixed][np.arange(len(mixed))[:, None], (k[:, None] + np.arange(3)) % 3]
    a, b, c = rot.T

    t_of = {(int(i), int(o)): float(t) for i, o, t in zip(contour.inner, contour.outer, contour.t)}
    codes = np.concatenate([np.minimum(a, b) * n + np.maximum(a, b), np.minimum(a, c) * n + np.maximum(a, c)])
    unique, index = np.unique(codes, return_inverse=True)
    e0, e1 = unique // n, unique % n
    inner = np.where(inside[e0], e0, e1)
    outer = np.where(inside[e0], e1, e0)
    t = np.array([t_of.get((int(i), int(o)), 0.5) for i, o in zip(inner, outer)])
    cut = t[:, None] * v[inner] + (1.0 - t)[:, None] * v[outer]
    p_in = n + np.arange(len(unique))  # copy on the inside
    p_out = n + len(unique) + np.arange(len(unique))
    ab, ac = index[: len(mixed)], index[len(mixed) :]
    a_in = inside[a]
    pab_a = np.where(a_in, p_in[ab], p_out[ab])
    pac_a = np.where(a_in, p_in[ac], p_out[ac])
    pab_o = np.where(a_in, p_out[ab], p_in[ab])
    pac_o = np.where(a_in, p_out[ac], p_in[ac])
    new_faces = np.vstack(
        [
            f[plain],
            np.column_stack([a, pab_a, pac_a]),
            np.column_stack([pab_o, b, c]),
            np.column_stack([pab_o, c, pac_o]),
        ]
    )
    origin = np.concatenate([plain, mixed, mixed, mixed])
    side = np.concatenate([inside, np.ones(len(unique), bool), np.zeros(len(unique), bool)])
    return np.vstack([v, cut, cut]), new_faces, side, origin


def vertex_areas(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """A third of the area of the faces around each vertex."""
    a, b, c = (vertices[faces[:, i]] for i in range(3))
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    out = np.zeros(len(vertices))
    np.add.at(out, faces.ravel(), np.repeat(area / 3.0, 3))
    return out


# ------------------------------------------------------------------------------ the pipeline


@dataclass
class KindResult:
    """Stages 2 and 3 of one feature kind on one mesh."""

    raw: np.ndarray  # vertex in a raw region (stage 2)
    smooth: np.ndarray  # vertex in a smooth region (stage 3)
    raw_region: np.ndarray  # raw region id of each vertex (stage 3's numbering), -1
    smooth_region: np.ndarray  # smooth region id of each vertex (the same ids), -1
    raw_contour: EdgeContour  # midpoint contour of the raw regions
    slid_contour: EdgeContour  # stage 3 with alpha = 0: raw regions, points slid
    smooth_contour: EdgeContour  # stage 3 with default parameters
    slid_stats: dict
    stats: dict


@dataclass
class MeshResult:
    """Both kinds on one mesh; the MeshSet is kept alive with its mesh."""

    name: str
    meshset: pymeshlab.MeshSet
    vertices: np.ndarray
    faces: np.ndarray
    kinds: dict[int, KindResult] = field(default_factory=dict)


def run_kind(ms: pymeshlab.MeshSet, vertices: np.ndarray, faces: np.ndarray, kind: int) -> KindResult:
    """Stages 1 and 2 with default parameters, then stage 3 twice on the raw regions: with
    alpha = 0 (the raw regions kept, only the contour points slid) and with default
    parameters."""
    ms.compute_scalar_feature_weights_by_hinge_angle(feature_kind=kind)
    ms.compute_selection_raw_feature_regions()
    raw = ms.current_mesh().vertex_selection_array().copy()
    slid = smooth_feature_regions(ms, alpha=0.0)
    if not np.array_equal(slid.region >= 0, raw):
        raise RuntimeError("stage 3 with alpha = 0 changed the raw regions")
    smooth = smooth_feature_regions(ms)
    inside = smooth.region >= 0
    return KindResult(
        raw,
        inside,
        slid.region,
        smooth.region,
        midpoint_contour(faces, raw),
        layer_contour(vertices, faces, slid.region, slid.boundaries),
        layer_contour(vertices, faces, smooth.region, smooth.boundaries),
        slid.stats,
        smooth.stats,
    )


def run_mesh(name: str) -> MeshResult:
    """Both kinds on the registry mesh ``name``."""
    ms = load_mesh(name)
    m = ms.current_mesh()
    r = MeshResult(name, ms, m.vertex_matrix().copy(), m.face_matrix().copy())
    for kind, _ in KINDS:
        r.kinds[kind] = run_kind(ms, r.vertices, r.faces, kind)
    return r


# ---------------------------------------------------------------------------------- pictures


def region_picture(
    r: MeshResult,
    kind: int,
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
    used, f = np.unique(f[kept[origin]], return_inverse=True)
    v, side, f = v[used], side[used], f.reshape(-1, 3)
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
    e = np.unique(np.sort(face_edges(r.faces[kept]).reshape(-1, 2), axis=1), axis=0)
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
    r: MeshResult,
    kind: int,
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


def upper_faces(r: MeshResult) -> np.ndarray | None:
    """The faces shown in a mesh's overview: all, or for a tall mesh (see ``UPPER_PARTS``)
    those in the upper part of its extent along its up axis."""
    if r.name not in UPPER_PARTS:
        return None
    axis, fraction = UPPER_PARTS[r.name]
    x = r.vertices[:, axis]
    cut = x.max() - fraction * (x.max() - x.min())
    return np.all(x[r.faces] >= cut, axis=1)


def overview_cells(r: MeshResult, m: Metrics, kind: int, size: int) -> list[tuple[Image.Image, str]]:
    """The raw and the smooth picture of one kind on a whole mesh, with their captions."""
    k = r.kinds[kind]
    view, kept = VIEWS[r.name], upper_faces(r)
    name = dict(KINDS)[kind]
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
    part = f" (upper {100 * UPPER_PARTS[r.name][1]:g} %)" if r.name in UPPER_PARTS else ""
    return [
        (
            raw,
            f"{r.name}{part}, {name}: raw\n{m.regions} regions, {m.raw_vertices} vertices\n"
            f"sum theta^2 = {m.turning_raw:.0f}",
        ),
        (
            smooth,
            f"smooth, alpha = {m.alpha:g}\n{m.smooth_vertices} vertices, "
            f"{m.symdiff_area:.1f} % area changed\n"
            f"sum theta^2 = {m.turning_smooth:.0f} ({m.reduction:.1f}x less)",
        ),
    ]


def close_up_cells(results: Mapping[str, MeshResult], size: int) -> list[tuple[Image.Image, str]]:
    """Raw and smooth pictures of every close-up, with their captions."""
    cells = []
    for c in CLOSE_UPS:
        r = results[c.mesh]
        k = r.kinds[c.kind]
        name = dict(KINDS)[c.kind]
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
            (raw, f"{c.mesh} {c.title}, {name}: raw region\nblack: midpoint contour, green: alpha = 0"),
            (smooth, f"{c.mesh} {c.title}, {name}: smooth region\nblack: smooth contour, grey: raw midpoint"),
        ]
    return cells


def quantized(path: Path) -> Path:
    """Rewrite a PNG with an adaptive 256-colour palette (a third of the size, no visible
    loss for these flat-shaded pictures)."""
    with Image.open(path) as im:
        q = im.convert("RGB").quantize(colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    q.save(path, format="PNG", optimize=True)
    return path


def figure(
    results: Sequence[MeshResult],
    metrics: Mapping[tuple[str, int], Metrics],
    out: Path,
    size: int,
    close_up_size: int,
) -> Path:
    """``stage3_raw_vs_smooth.png``: overviews of both kinds on every mesh, then close-ups."""
    alpha = next(iter(metrics.values())).alpha
    overview = [
        cell
        for r in results
        for kind, _ in KINDS
        for cell in overview_cells(r, metrics[(r.name, kind)], kind, size)
    ]
    close = close_up_cells({r.name: r for r in results}, close_up_size)
    path = out / "stage3_raw_vs_smooth.png"
    with tempfile.TemporaryDirectory() as tmp:
        top = render_grid(
            Path(tmp) / "overview.png",
            [p for p, _ in overview],
            columns=4,
            labels=[c for _, c in overview],
            font_size=18,
            title="Stage 3: raw feature regions (stage 2, bounded by their midpoint "
            "contour) against smooth feature regions (stage 3, default "
            f"parameters, alpha = {alpha:g}, bounded by the optimised "
            "contour)\nlight red: convex, light blue: concave; sum theta^2: "
            "sum of squared turning angles of the boundaries (radians^2)",
        )
        bottom = render_grid(
            Path(tmp) / "close_ups.png",
            [p for p, _ in close],
            columns=4,
            labels=[c for _, c in close],
            font_size=18,
            title="Close-ups with the mesh edges. Raw: the midpoint contour "
            "(black) and the contour of stage 3 with alpha = 0 (green: "
            "the same region, points slid along their edges).\nSmooth: "
            "the smooth contour (black) over the raw midpoint contour "
            "(grey)",
        )
        stack(path, [top, bottom])
    return quantized(path)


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


def measure(r: MeshResult, kind: int, alpha: float) -> Metrics:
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
        turning_raw=squared_turning(k.raw_contour.polylines(r.vertices)),
        turning_slid=squared_turning(k.slid_contour.polylines(r.vertices)),
        turning_smooth=squared_turning(k.smooth_contour.polylines(r.vertices)),
        area_kept=kept,
        stats=k.stats,
    )


def smoothness_table(results: Sequence[MeshResult], metrics: Mapping[tuple[str, int], Metrics]) -> str:
    """Markdown table of :class:`Metrics`, one row per mesh and kind."""
    rows = [
        "| mesh | kind | regions | loops | vertices raw → smooth | sym. diff. (% of raw "
        "vertices) | sym. diff. (% of raw area) | Σθ² raw midpoint | Σθ² α = 0 | Σθ² smooth "
        "| reduction (raw / smooth) | area kept per region, min / median / max | regions below "
        "50 % | J before → after | I before → after |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in results:
        for kind, name in KINDS:
            m = metrics[(r.name, kind)]
            s = m.stats
            rows.append(
                f"| {r.name} | {name} | {m.regions} | {m.loops} | {m.raw_vertices} → "
                f"{m.smooth_vertices} | {m.symdiff_vertices:.1f} | {m.symdiff_area:.1f} | "
                f"{m.turning_raw:.0f} | {m.turning_slid:.0f} | {m.turning_smooth:.0f} | "
                f"{m.reduction:.1f}× | {m.area_kept.min():.2f} / {np.median(m.area_kept):.2f} / "
                f"{m.area_kept.max():.2f} | {np.count_nonzero(m.area_kept < 0.5)} | "
                f"{float(s['energy_before']):.1f} → "
                f"{float(s['energy_after']):.1f} | {float(s['internal_before']):.1f} → "
                f"{float(s['internal_after']):.1f} |"
            )
    return "\n".join(rows)


def sliding_share(metrics: Mapping[tuple[str, int], Metrics]) -> str:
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
        "midpoint contour to the smooth one; the vertex moves of stage 3 give the rest.\n"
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
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=REPO / "docs" / "images")
    parser.add_argument("--table", type=Path, default=REPO / "docs" / "stage3_smoothness.md")
    parser.add_argument("--size", type=int, default=460, help="pixels per picture")
    args = parser.parse_args()
    meshlab_featreg.load()
    args.out.mkdir(parents=True, exist_ok=True)

    start = time.perf_counter()
    results = [run_mesh(name) for name in MESHES]
    ms = results[0].meshset
    alpha = float(f"{ms.filter_parameter_values('compute_selection_smooth_feature_regions')['alpha']:.6g}")
    metrics = {(r.name, kind): measure(r, kind, alpha) for r in results for kind, _ in KINDS}
    table = smoothness_table(results, metrics)
    print(table)
    args.table.parent.mkdir(parents=True, exist_ok=True)
    args.table.write_text(
        "# Stage 3: how much smoother the feature-region boundaries get\n\n"
        "Written by `scripts/render_stage3_gallery.py`: stages 1 and 2 with default parameters, "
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
