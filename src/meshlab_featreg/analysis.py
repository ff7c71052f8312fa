"""Geometry for judging feature curves and regions against known answers, on numpy arrays.

Used by the robustness benchmark (``benchmarks/robustness.py``) and the tests: the creases of a
mesh (its edges whose hinge angle passes a limit), noise along the normals in units of the mean
edge length, precision and recall of curves against creases, and the overlap of regions found on
two triangulations of one surface. Every length is in the units of the mesh's vertices unless a
name says "edges" (a multiple of the mean edge length ``mean_edge_length(V, F)``).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.spatial import cKDTree

#: The two kinds of creases, as the feature kinds they are compared with.
CREASE_KINDS = ("convex", "concave")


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


def mean_edge_length(V: np.ndarray, F: np.ndarray) -> float:
    """Mean length of the edges of ``F`` (each undirected edge once)."""
    F = np.asarray(F, dtype=np.int64)
    half = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    e = np.unique(half, axis=0)
    V = np.asarray(V, dtype=float)
    return float(np.linalg.norm(V[e[:, 0]] - V[e[:, 1]], axis=1).mean())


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
    (k, 2, 3) segment arrays per kind (``"convex"``: positive angles, ``"concave"``: negative)."""
    E, angle = hinge_angles(V, F)
    V = np.asarray(V, dtype=float)
    limit = np.radians(min_angle_deg)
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


def sample_segments(segments: np.ndarray, spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """Points along (k, 2, 3) segments about ``spacing`` apart, and the length each stands for."""
    segments = np.asarray(segments, dtype=float).reshape(-1, 2, 3)
    if len(segments) == 0:
        return np.zeros((0, 3)), np.zeros(0)
    length = np.linalg.norm(segments[:, 1] - segments[:, 0], axis=1)
    count = np.maximum(1, np.ceil(length / spacing).astype(int))
    seg = np.repeat(np.arange(len(segments)), count)
    start = np.repeat(np.cumsum(count) - count, count)
    t = (np.arange(len(seg)) - start + 0.5) / count[seg]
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
    cp, cw = sample_segments(polyline_segments(curves), spacing)
    kp, kw = sample_segments(creases, spacing)
    if len(cp) == 0 or len(kp) == 0:
        return (1.0 if len(cp) == 0 else 0.0), (1.0 if len(kp) == 0 else 0.0)
    near_crease = cKDTree(kp).query(cp, distance_upper_bound=tolerance)[0] <= tolerance
    near_curve = cKDTree(cp).query(kp, distance_upper_bound=tolerance)[0] <= tolerance
    return float(cw[near_crease].sum() / cw.sum()), float(kw[near_curve].sum() / kw.sum())


def median_offset(curves: Sequence[np.ndarray], creases: np.ndarray, spacing: float) -> float:
    """Median distance from the curves' points to the nearest crease (NaN without either)."""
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

    def one_way(Va, Fa, ia, Vb, ib):
        nearest = cKDTree(np.asarray(Vb, dtype=float)).query(np.asarray(Va, dtype=float))[1]
        a = vertex_areas(Va, Fa)
        other = np.asarray(ib, dtype=bool)[nearest]
        mine = np.asarray(ia, dtype=bool)
        union = a[mine | other].sum()
        return 1.0 if union == 0 else float(a[mine & other].sum() / union)

    return 0.5 * (one_way(V1, F1, inside1, V2, inside2) + one_way(V2, F2, inside2, V1, inside1))
