"""Geometry for judging feature curves and regions against known answers, on numpy arrays.

Used by the robustness benchmark (``benchmarks/robustness.py``), the figure scripts of
``docs/figures`` and the tests: the edges, edge lengths and vertex areas of a mesh; its creases
(its edges whose hinge angle passes a limit, signed as stage 1 reads them, or the sharp creases of
a CAD part whatever its orientation); noise along the normals in units of the mean edge length;
precision and recall of curves against creases and the distances between two sets of segments;
the sum of squared turning angles of polylines; the overlap of regions found on two
triangulations of one surface; and the parts and midpoint refinements of a mesh that pictures
show. Every length is in the units of the mesh's vertices unless a name says "edges" (a multiple
of the mean edge length ``mean_edge_length(V, F)``). The distance measures need scipy (its
k-d tree), the rest numpy only.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

#: The two kinds of creases, as the feature kinds they are compared with.
CREASE_KINDS = ("convex", "concave")

#: How far below its limit, in degrees, a hinge angle still makes a crease (crease_segments).
CREASE_ANGLE_TOLERANCE_DEG = 1e-3


def edges_of(F: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The undirected edges of the triangles ``F`` (m, 3): ``(E, face0, face1)`` with ``E`` (k, 2)
    the vertex pairs of the edges that have two faces (as in face0's order), ``face0`` and
    ``face1`` their faces; border and non-manifold edges are left out."""
    F = np.asarray(F, dtype=np.int64)
    half = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    face = np.tile(np.arange(len(F)), 3)
    key = np.sort(half, axis=1)
    order = np.lexsort((key[:, 1], key[:, 0]))
    k = key[order]
    same = np.all(k[1:] == k[:-1], axis=1)
    first = np.flatnonzero(same)
    # exactly two half-edges: not part of a run of three or more
    single = np.ones(len(first), dtype=bool)
    if len(first) > 1:
        run = np.diff(first) == 1
        single[1:] &= ~run
        single[:-1] &= ~run
    first = first[single]
    a, b = order[first], order[first + 1]
    return half[a], face[a], face[b]


def face_edges(F: np.ndarray) -> np.ndarray:
    """The edges of every face in order (01, 12, 20), shape (m, 3, 2)."""
    F = np.asarray(F, dtype=np.int64)
    return np.stack([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]], axis=1)


def unique_pairs(pairs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The distinct rows of ``pairs`` ((k, 2) non-negative integers) in lexicographic order, and
    for each row the index of its distinct row: ``np.unique(pairs, axis=0, return_inverse=True)``
    through one integer key per row (numpy sorts rows as opaque records, which took 0.26 s per
    call on the 130K edges of a refined CAD part, against 0.01 s)."""
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    if len(pairs) == 0:
        return pairs, np.zeros(0, dtype=np.int64)
    base = int(pairs.max()) + 1  # below 2**31 for vertex indices: the keys fit in 63 bits
    keys, inverse = np.unique(pairs[:, 0] * base + pairs[:, 1], return_inverse=True)
    return np.column_stack([keys // base, keys % base]), inverse.reshape(-1)


def unique_edges(F: np.ndarray) -> np.ndarray:
    """Every undirected edge of the faces once, as (k, 2) sorted vertex pairs in lexicographic
    order."""
    return unique_pairs(np.sort(face_edges(F).reshape(-1, 2), axis=1))[0]


def edge_lengths(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """The length of every edge of ``F`` (each undirected edge once, as :func:`unique_edges`)."""
    e = unique_edges(F)
    V = np.asarray(V, dtype=float)
    return np.linalg.norm(V[e[:, 0]] - V[e[:, 1]], axis=1)


def mean_edge_length(V: np.ndarray, F: np.ndarray) -> float:
    """Mean length of the edges of ``F`` (each undirected edge once)."""
    return float(edge_lengths(V, F).mean())


def face_normals(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Unit normals of the triangles (counter-clockwise seen from outside)."""
    V, F = np.asarray(V, dtype=float), np.asarray(F, dtype=np.int64)
    n = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def vertex_normals(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Area-weighted unit vertex normals."""
    V, F = np.asarray(V, dtype=float), np.asarray(F, dtype=np.int64)
    n = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    N = np.zeros_like(V)
    for j in range(3):
        np.add.at(N, F[:, j], n)
    length = np.linalg.norm(N, axis=1, keepdims=True)
    return N / np.where(length > 0, length, 1.0)


def hinge_angles(V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The interior edges ``E`` (k, 2) and their signed hinge angles (radians, positive where
    convex), as stage 1's Eq. 1 reads them."""
    E, f0, f1 = edges_of(F)
    V = np.asarray(V, dtype=float)
    n0, n1 = face_normals(V, F)[f0], face_normals(V, F)[f1]
    direction = V[E[:, 1]] - V[E[:, 0]]
    x = np.cross(n0, n1)
    sin = np.linalg.norm(x, axis=1) * np.sign(np.einsum("ij,ij->i", x, direction))
    return E, np.arctan2(sin, np.einsum("ij,ij->i", n0, n1))


def crease_segments(V: np.ndarray, F: np.ndarray, min_angle_deg: float = 45.0) -> dict[str, np.ndarray]:
    """The creases of a mesh: its edges whose hinge angle is at least ``min_angle_deg``, as
    (k, 2, 3) segment arrays per kind (``"convex"``: positive angles, ``"concave"``: negative).

    An angle within ``CREASE_ANGLE_TOLERANCE_DEG`` below the limit counts: a model's crease of
    exactly the limit, written in single precision, reads a little less (anchor_dense's 45-degree
    creases read 44.99997 degrees)."""
    E, angle = hinge_angles(V, F)
    V = np.asarray(V, dtype=float)
    limit = np.radians(min_angle_deg - CREASE_ANGLE_TOLERANCE_DEG)
    return {"convex": V[E[angle >= limit]], "concave": V[E[angle <= -limit]]}


def add_normal_noise(V: np.ndarray, F: np.ndarray, amplitude: float, seed: int = 0) -> np.ndarray:
    """``V`` displaced along the vertex normals by Gaussian noise of standard deviation
    ``amplitude`` mean edge lengths (a seeded generator: the same call gives the same mesh)."""
    V = np.asarray(V, dtype=float)
    if amplitude == 0:
        return V.copy()
    rng = np.random.default_rng(seed)
    step = rng.standard_normal(len(V)) * amplitude * mean_edge_length(V, F)
    return V + vertex_normals(V, F) * step[:, None]


def sample_segments(
    segments: np.ndarray, spacing: float, ends: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Points along (k, 2, 3) segments at most ``spacing`` apart: each segment cut into equal
    pieces, the middles of the pieces with the length each stands for (the piece's), or with
    ``ends`` the ends of the pieces (both ends of the segment included, for the point clouds that
    distances are taken to) with the pieces' length."""
    segments = np.asarray(segments, dtype=float).reshape(-1, 2, 3)
    if len(segments) == 0:
        return np.zeros((0, 3)), np.zeros(0)
    length = np.linalg.norm(segments[:, 1] - segments[:, 0], axis=1)
    count = np.maximum(1, np.ceil(length / spacing).astype(int))
    per = count + 1 if ends else count
    seg = np.repeat(np.arange(len(segments)), per)
    start = np.repeat(np.cumsum(per) - per, per)
    t = (np.arange(len(seg)) - start + (0.0 if ends else 0.5)) / count[seg]
    points = segments[seg, 0] + t[:, None] * (segments[seg, 1] - segments[seg, 0])
    return points, (length / count)[seg]


def polyline_segments(polylines: Sequence[np.ndarray]) -> np.ndarray:
    """The consecutive point pairs of polylines (a closed loop repeats its first point), as
    (k, 2, 3) segments; a one-point polyline gives none."""
    parts = [np.stack([p[:-1], p[1:]], axis=1) for p in polylines if len(p) > 1]
    return np.concatenate(parts) if parts else np.zeros((0, 2, 3))


def precision_recall(
    curves: Sequence[np.ndarray], creases: np.ndarray, tolerance: float, spacing: float
) -> tuple[float, float]:
    """Precision (the share of the curves' length within ``tolerance`` of a crease) and recall
    (the share of the creases' length within ``tolerance`` of a curve), both sampled every
    ``spacing``. No curve gives precision 1 (nothing wrong was drawn); no crease gives recall 1."""
    from scipy.spatial import cKDTree

    cp, cw = sample_segments(polyline_segments(curves), spacing)
    kp, kw = sample_segments(creases, spacing)
    if len(cp) == 0 or len(kp) == 0:
        return (1.0 if len(cp) == 0 else 0.0), (1.0 if len(kp) == 0 else 0.0)
    near_crease = cKDTree(kp).query(cp, distance_upper_bound=tolerance)[0] <= tolerance
    near_curve = cKDTree(cp).query(kp, distance_upper_bound=tolerance)[0] <= tolerance
    return float(cw[near_crease].sum() / cw.sum()), float(kw[near_curve].sum() / kw.sum())


def median_offset(curves: Sequence[np.ndarray], creases: np.ndarray, spacing: float) -> float:
    """Median distance from the curves' points to the nearest crease (NaN without either)."""
    from scipy.spatial import cKDTree

    cp, _ = sample_segments(polyline_segments(curves), spacing)
    kp, _ = sample_segments(creases, spacing / 4)
    if len(cp) == 0 or len(kp) == 0:
        return float("nan")
    return float(np.median(cKDTree(kp).query(cp)[0]))


def vertex_areas(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """One third of the area of each incident triangle, per vertex (as the stages weigh vertices)."""
    V, F = np.asarray(V, dtype=float), np.asarray(F, dtype=np.int64)
    a = 0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1)
    out = np.zeros(len(V))
    for j in range(3):
        np.add.at(out, F[:, j], a / 3)
    return out


def transferred_iou(
    V1: np.ndarray, F1: np.ndarray, inside1: np.ndarray, V2: np.ndarray, F2: np.ndarray, inside2: np.ndarray
) -> float:
    """Intersection over union of two selections of one surface given on two meshes, as areas:
    each vertex of one mesh takes the selection of the nearest vertex of the other, and the
    area-weighted IoU is averaged over both directions."""
    from scipy.spatial import cKDTree

    def one_way(Va: np.ndarray, Fa: np.ndarray, ia: np.ndarray, Vb: np.ndarray, ib: np.ndarray) -> float:
        """The area-weighted IoU of the selection ``ia`` of mesh a and that of b moved onto a."""
        nearest = cKDTree(np.asarray(Vb, dtype=float)).query(np.asarray(Va, dtype=float))[1]
        a = vertex_areas(Va, Fa)
        other = np.asarray(ib, dtype=bool)[nearest]
        mine = np.asarray(ia, dtype=bool)
        union = a[mine | other].sum()
        return 1.0 if union == 0 else float(a[mine & other].sum() / union)

    return 0.5 * (one_way(V1, F1, inside1, V2, inside2) + one_way(V2, F2, inside2, V1, inside1))


# ------------------------------------------------------------------------ sharp creases


@dataclass
class SharpCreases:
    """The sharp creases of a mesh (:func:`sharp_creases`): ``edges`` (k, 2) sorted vertex pairs,
    their unsigned dihedral angle in ``degrees`` and whether each is ``convex``;
    ``inconsistent`` counts the edges with two faces oriented inconsistently (their angle is not
    meaningful, they are never creases)."""

    edges: np.ndarray
    degrees: np.ndarray
    convex: np.ndarray
    inconsistent: int

    def segments(self, vertices: np.ndarray) -> np.ndarray:
        """The creases as (k, 2, 3) segments."""
        return np.asarray(vertices, dtype=float)[self.edges].reshape(-1, 2, 3)


def sharp_creases(V: np.ndarray, F: np.ndarray, min_degrees: float = 30.0) -> SharpCreases:
    """The edges with exactly two faces, oriented alike, whose unit normals are more than
    ``min_degrees`` apart (the unsigned dihedral angle: what makes a crease of a CAD part,
    whichever way the faces are oriented). Convex: the far corner of one face lies below the
    other face's plane, the normals pointing outwards (the signed volume decides which way that
    is). Unlike :func:`crease_segments`, which signs the angle as stage 1 reads it, this trusts
    neither the orientation of the whole mesh nor that of every face."""
    v = np.asarray(V, dtype=float)
    f = np.asarray(F, dtype=np.int64)
    a, b, c = (v[f[:, i]] for i in range(3))
    normal = np.cross(b - a, c - a)
    centre = v.mean(axis=0)
    volume = float(np.einsum("ij,ij->", a - centre, np.cross(b - centre, c - centre)))
    normal *= -1.0 if volume < 0 else 1.0
    normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-300)
    directed = face_edges(f).reshape(-1, 2)  # (3m, 2): edge k of face k // 3
    opposite = f[:, [2, 0, 1]].reshape(-1)  # the corner not on that edge
    key = np.sort(directed, axis=1)
    code = key[:, 0] * len(v) + key[:, 1]
    order = np.argsort(code, kind="stable")
    _, start, count = np.unique(code[order], return_index=True, return_counts=True)
    two = start[count == 2]
    i, j = order[two], order[two + 1]  # the two half-edges of each edge
    fi, fj = i // 3, j // 3
    consistent = directed[i, 0] == directed[j, 1]
    degrees = np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", normal[fi], normal[fj]), -1.0, 1.0)))
    sharp = consistent & (degrees > min_degrees)
    convex = np.einsum("ij,ij->i", v[opposite[j]] - v[directed[i, 0]], normal[fi]) < 0
    return SharpCreases(key[i][sharp], degrees[sharp], convex[sharp], int(np.count_nonzero(~consistent)))


# ---------------------------------------------------------------------- segment distances


@dataclass
class SegmentDistances:
    """Samples of some segments (:func:`segment_distances`): the ``distance`` of each to other
    segments and the ``weight`` (the length it stands for), both in the unit of that call."""

    distance: np.ndarray
    weight: np.ndarray

    @property
    def length(self) -> float:
        """The segments' total length."""
        return float(self.weight.sum())

    def near(self, tolerance: float) -> float:
        """Percentage of the length within ``tolerance`` of the other segments (NaN without
        segments)."""
        if self.weight.size == 0:
            return float("nan")
        return 100.0 * float(self.weight[self.distance <= tolerance].sum()) / self.length

    def mean(self) -> float:
        """Length-weighted mean distance (NaN without segments)."""
        if self.weight.size == 0:
            return float("nan")
        return float(np.average(self.distance, weights=self.weight))


def segment_distances(
    p: np.ndarray, q: np.ndarray, unit: float, sample_step: float = 0.1, cloud_step: float = 0.05
) -> SegmentDistances:
    """How far the segments ``p`` (k, 2, 3) lie from the segments ``q``: ``p`` sampled every
    ``sample_step`` units (the middles of equal pieces, :func:`sample_segments`), ``q`` sampled
    every ``cloud_step`` units with the pieces' ends (a k-d tree), and the distance from each
    sample to that cloud (infinite without ``q``; it overestimates by at most half a
    ``cloud_step``). Lengths and distances are divided by ``unit`` (e.g. the mean edge length)."""
    from scipy.spatial import cKDTree

    if len(p) == 0:
        return SegmentDistances(np.zeros(0), np.zeros(0))
    points, weights = sample_segments(p, sample_step * unit)
    if len(q) == 0:
        return SegmentDistances(np.full(len(points), np.inf), weights / unit)
    cloud, _ = sample_segments(q, cloud_step * unit, ends=True)
    d, _ = cKDTree(cloud).query(points)
    return SegmentDistances(d / unit, weights / unit)


# ----------------------------------------------------------------------- turning angles


def squared_turning_angles(polylines: Sequence[tuple[np.ndarray, bool]]) -> float:
    """Sum of squared turning angles (radians) of ``(points, closed)`` polylines: the angle
    between consecutive segments at each vertex, cyclically for closed loops and at the interior
    vertices of open chains. Repeated points (a contour through a mesh vertex) are merged first,
    and a loop's last point equal to its first is dropped. A smooth closed curve sampled finely
    gives about (total curvature)^2 / points; a regular n-gon n (2 pi / n)^2."""
    total = 0.0
    for points, closed in polylines:
        p = _distinct_points(np.asarray(points, dtype=float), closed)
        if len(p) < 3:
            continue
        if closed:
            u = np.roll(p, -1, axis=0) - p  # segment leaving each vertex
            w = p - np.roll(p, 1, axis=0)  # segment arriving at it
        else:
            u, w = p[2:] - p[1:-1], p[1:-1] - p[:-2]
        cross = np.linalg.norm(np.cross(w, u), axis=1)
        total += float((np.arctan2(cross, (w * u).sum(axis=1)) ** 2).sum())
    return total


def _distinct_points(p: np.ndarray, closed: bool) -> np.ndarray:
    """``p`` without points equal to their predecessor (within 1e-9 of the polyline's extent)
    and, for a loop, without a last point equal to the first."""
    if len(p) < 2:
        return p
    tol = 1e-9 * max(float(np.ptp(p, axis=0).max()), 1e-300)
    keep = np.ones(len(p), dtype=bool)
    keep[1:] = np.linalg.norm(np.diff(p, axis=0), axis=1) > tol
    p = p[keep]
    if closed and len(p) > 1 and np.linalg.norm(p[0] - p[-1]) <= tol:
        p = p[:-1]
    return p


# ---------------------------------------------------------------------- parts of a mesh


def faces_above(V: np.ndarray, F: np.ndarray, axis: int, fraction: float) -> np.ndarray:
    """The faces (a mask) whose vertices all lie in the upper ``fraction`` of the mesh's extent
    along ``axis`` (e.g. the upper body of a standing figure)."""
    x = np.asarray(V, dtype=float)[:, axis]
    cut = x.max() - fraction * (x.max() - x.min())
    return np.all(x[np.asarray(F, dtype=np.int64)] >= cut, axis=1)


def submesh(
    V: np.ndarray, F: np.ndarray, keep: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The faces ``keep`` (a mask; None: all) and the vertices they use: ``(vertices, faces,
    index)`` with ``index`` the number in ``V`` of each vertex kept (in increasing order)."""
    f = np.asarray(F, dtype=np.int64)
    index, inverse = np.unique(f if keep is None else f[keep], return_inverse=True)
    return np.asarray(V)[index], inverse.reshape(-1, 3), index


def subdivide_midpoints(
    V: np.ndarray, F: np.ndarray, masks: Sequence[np.ndarray] = ()
) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
    """Every triangle split into four at its edges' midpoints (the surface unchanged, for
    pictures whose colours are interpolated across each triangle): ``(vertices, faces,
    masks)``, the input vertices first, then one per edge (:func:`unique_edges` order). A new
    vertex is in a per-vertex mask if both ends of its edge are, so that region borders get
    sharper while one-vertex-wide strips stay visible."""
    V = np.asarray(V, dtype=float)
    f = np.asarray(F, dtype=np.int64)
    edges = np.sort(face_edges(f).transpose(1, 0, 2).reshape(-1, 2), axis=1)  # all 01, all 12, all 20
    unique, index = unique_pairs(edges)
    mid = len(V) + index.reshape(3, -1).T  # midpoints of edges 01, 12, 20
    v = np.vstack([V, 0.5 * (V[unique[:, 0]] + V[unique[:, 1]])])
    out = [np.concatenate([m, m[unique[:, 0]] & m[unique[:, 1]]]) for m in masks]
    a, b, c = f.T
    ab, bc, ca = mid.T
    f4 = np.vstack([np.column_stack(t) for t in ((a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca))])
    return v, f4, out


def _lex_less(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Row-wise ``p < q`` in lexicographic order of the coordinates, for (k, 3) points."""
    less = p[:, 2] < q[:, 2]
    for k in (1, 0):
        less = (p[:, k] < q[:, k]) | ((p[:, k] == q[:, k]) & less)
    return less


def _rotated(F: np.ndarray, mid: np.ndarray, start: np.ndarray) -> tuple[np.ndarray, ...]:
    """The corners (a, b, c) and the midpoints of the edges (ab, bc, ca) of faces ``F`` with
    edge midpoints ``mid`` (-1 for none), each face read from its corner ``start``."""
    order = (start[:, None] + np.arange(3)) % 3
    f, m = np.take_along_axis(F, order, axis=1), np.take_along_axis(mid, order, axis=1)
    return (*f.T, *m.T)


def split_long_edges(
    V: np.ndarray, F: np.ndarray, max_length: float, max_passes: int = 64
) -> tuple[np.ndarray, np.ndarray]:
    """The mesh with every edge longer than ``max_length`` split at its midpoint, pass after
    pass until none is: ``(vertices, faces)``, the input vertices first and the surface and the
    faces' orientation unchanged. Each face is split by the pattern of its split edges: one, into
    two from the midpoint to the opposite corner; three, into four; two, into the triangle at
    the corner they share and the rest along its shorter diagonal, of two equally long ones the
    one that holds the lexicographically least point. So the result depends on the geometry only:
    the same up to the numbering of the new vertices whatever the numbering of the vertices and
    faces and whichever way the faces point. (MeshLab's Subdivision Surfaces: Midpoint splits
    alike, but breaks ties of diagonals by the faces' vertex order.)"""
    V = np.asarray(V, dtype=float)
    F = np.asarray(F, dtype=np.int64)
    for _ in range(max_passes):
        edges = np.sort(face_edges(F), axis=2).reshape(-1, 2)
        unique, inverse = unique_pairs(edges)
        long = np.linalg.norm(V[unique[:, 0]] - V[unique[:, 1]], axis=1) > max_length
        if not long.any():
            break
        new = np.full(len(unique), -1, dtype=np.int64)
        new[long] = len(V) + np.arange(int(long.sum()))
        V = np.vstack([V, 0.5 * (V[unique[long, 0]] + V[unique[long, 1]])])
        mid = new[inverse.reshape(-1, 3)]  # midpoints of the edges 01, 12, 20, -1 where not split
        split = mid >= 0
        count = split.sum(axis=1)
        out = [F[count == 0]]
        one = count == 1  # read from the split edge's first corner: ab split
        a, b, c, ab, _, _ = _rotated(F[one], mid[one], np.argmax(split[one], axis=1))
        out += [np.column_stack([a, ab, c]), np.column_stack([ab, b, c])]
        two = count == 2  # read so that ca is the edge left whole: ab and bc split
        a, b, c, ab, bc, _ = _rotated(F[two], mid[two], (np.argmin(split[two], axis=1) + 1) % 3)
        pa, pc, pab, pbc = V[a], V[c], V[ab], V[bc]
        d_a = np.sum((pa - pbc) ** 2, axis=1)  # diagonal a - bc
        d_c = np.sum((pc - pab) ** 2, axis=1)  # diagonal c - ab
        least_a = np.where(_lex_less(pa, pbc)[:, None], pa, pbc)
        least_c = np.where(_lex_less(pc, pab)[:, None], pc, pab)
        at_a = (d_a < d_c) | ((d_a == d_c) & _lex_less(least_a, least_c))
        out.append(np.column_stack([ab, b, bc]))
        out += [np.column_stack([a[at_a], ab[at_a], bc[at_a]]), np.column_stack([a[at_a], bc[at_a], c[at_a]])]
        at_c = ~at_a
        out += [np.column_stack([a[at_c], ab[at_c], c[at_c]]), np.column_stack([ab[at_c], bc[at_c], c[at_c]])]
        three = count == 3
        a, b, c, ab, bc, ca = _rotated(F[three], mid[three], np.zeros(int(three.sum()), dtype=np.int64))
        out += [np.column_stack(t) for t in ((a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca))]
        F = np.vstack(out)
    return V, F
