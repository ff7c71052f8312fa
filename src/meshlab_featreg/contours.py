"""Contours of vertex sets on the edges of a mesh, on numpy arrays: the contour a level-set method
draws (every point at the middle of its edge, :func:`midpoint_contour`), stage 3's boundary
polylines matched to the edges they lie on (:func:`contour_on_edges`), the polylines cut to a part
of the mesh (:meth:`EdgeContour.drawn`, :func:`kept_runs`) and the mesh cut along a contour so that
colours end exactly on it (:func:`cut_along`). The figure scripts of ``docs/figures`` draw stage
3's raw and smooth boundaries with them.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from .analysis import face_edges, unique_edges
from .layers import Boundary


@dataclass
class EdgeContour:
    """Polylines whose points lie on mesh edges: point k is
    ``t[k] * V[inner[k]] + (1 - t[k]) * V[outer[k]]`` (``inner`` in the vertex set, ``outer``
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


def kept_runs(
    points: np.ndarray, chains: Sequence[np.ndarray], closed: Sequence[bool], ok: np.ndarray
) -> list[np.ndarray]:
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


def chain_segments(n_points: int, segments: np.ndarray) -> tuple[list[np.ndarray], list[bool]]:
    """Join segments (pairs of point ids, every point in at most two) into polylines: open
    chains from their ends first, then closed loops. Returns ``(chains, closed)``."""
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


def contour_on_edges(
    vertices: np.ndarray, faces: np.ndarray, region: np.ndarray, boundaries: Sequence[Boundary]
) -> EdgeContour:
    """Stage 3's boundary polylines (:meth:`KindResult.boundary_polylines` or a boundary layer's
    :func:`~meshlab_featreg.layers.boundary_polylines`) as an :class:`EdgeContour` of the mesh:
    each point is matched to the edge it lies on among the edges leaving its region
    (``region``: the smooth region of each vertex, -1 outside). Raises ValueError if a point
    lies on none of them (a boundary of another mesh or region numbering)."""
    e = unique_edges(faces)
    inside = region >= 0
    e = e[inside[e[:, 0]] != inside[e[:, 1]]]
    inner = np.where(inside[e[:, 0]], e[:, 0], e[:, 1])
    outer = np.where(inside[e[:, 0]], e[:, 1], e[:, 0])
    by_region = {int(r): np.flatnonzero(region[inner] == r) for r in np.unique(region[inner])}
    ins, outs, ts, chains, closed = [], [], [], [], []
    count, worst = 0, 0.0
    for b in boundaries:
        cand = by_region.get(b.region)
        if cand is None or len(b.points) == 0:
            raise ValueError(f"boundary of region {b.region} matches no edge of the region")
        best, best_t, distance = _nearest_edge_points(b.points, vertices[inner[cand]], vertices[outer[cand]])
        worst = max(worst, distance)
        ins.append(inner[cand][best])
        outs.append(outer[cand][best])
        ts.append(best_t)
        chains.append(np.arange(count, count + len(b.points)))
        closed.append(b.closed)
        count += len(b.points)
    if worst > 1e-7 * float(np.linalg.norm(np.ptp(vertices, axis=0))):
        raise ValueError(f"a boundary point lies {worst:.3g} away from every region edge")
    if not chains:
        z = np.zeros(0, dtype=np.int64)
        return EdgeContour(z, z, np.zeros(0))
    return EdgeContour(np.concatenate(ins), np.concatenate(outs), np.concatenate(ts), chains, closed)


def _nearest_edge_points(
    points: np.ndarray, A: np.ndarray, B: np.ndarray, batch: int = 256
) -> tuple[np.ndarray, np.ndarray, float]:
    """For each point, the nearest of the segments ``B[c]``-``A[c]``: ``(segment, t, worst)``
    with the point nearest at ``t * A + (1 - t) * B`` and ``worst`` the largest distance of a
    point to its segment. Points are handled ``batch`` at a time (memory)."""
    d = A - B
    dd = np.maximum((d * d).sum(axis=1), 1e-300)
    best = np.empty(len(points), dtype=np.int64)
    best_t = np.empty(len(points))
    worst = 0.0
    for lo in range(0, len(points), batch):
        p = points[lo : lo + batch]
        t = np.clip(np.einsum("pcj,cj->pc", p[:, None, :] - B[None], d) / dd, 0.0, 1.0)
        q = B[None] + t[..., None] * d[None]
        dist = ((p[:, None, :] - q) ** 2).sum(axis=2)
        k = np.argmin(dist, axis=1)
        best[lo : lo + batch] = k
        best_t[lo : lo + batch] = t[np.arange(len(p)), k]
        worst = max(worst, float(np.sqrt(dist[np.arange(len(p)), k].max())))
    return best, best_t, worst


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
    odd = (s != np.roll(s, -1, axis=1)) & (s != np.roll(s, 1, axis=1))  # (m, 3): the lone corner
    mixed = np.flatnonzero(odd.any(axis=1))
    plain = np.flatnonzero(~odd.any(axis=1))
    k = np.argmax(odd[mixed], axis=1)
    a, b, c = f[mixed][np.arange(len(mixed))[:, None], (k[:, None] + np.arange(3)) % 3].T
    # The two cut edges of each mixed face (ab, ac), one cut point each.
    codes = np.concatenate([np.minimum(a, b) * n + np.maximum(a, b), np.minimum(a, c) * n + np.maximum(a, c)])
    unique, index = np.unique(codes, return_inverse=True)
    e0, e1 = unique // n, unique % n
    inner = np.where(inside[e0], e0, e1)
    outer = np.where(inside[e0], e1, e0)
    t_of = {(int(i), int(o)): float(t) for i, o, t in zip(contour.inner, contour.outer, contour.t)}
    t = np.array([t_of.get((int(i), int(o)), 0.5) for i, o in zip(inner, outer)])
    cut = t[:, None] * v[inner] + (1.0 - t)[:, None] * v[outer]
    p_in = n + np.arange(len(unique))  # copy on the inside
    p_out = n + len(unique) + np.arange(len(unique))
    ab, ac = index[: len(mixed)], index[len(mixed) :]
    a_in = inside[a]
    pab_a, pac_a = np.where(a_in, p_in[ab], p_out[ab]), np.where(a_in, p_in[ac], p_out[ac])
    pab_o, pac_o = np.where(a_in, p_out[ab], p_in[ab]), np.where(a_in, p_out[ac], p_in[ac])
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
