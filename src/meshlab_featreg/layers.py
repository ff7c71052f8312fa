"""Reading what the stage filters write into a ``pymeshlab.MeshSet``: the boundary and curve
layers (polylines), the cut mesh, and stages 2, 3 and 4 applied with their results read back
(the demo and the figure scripts use these). Like the all-stages filter, they skip a stage with
nothing to work on: stage 2 on a kind without any feature, stages 3 and 4 without a region."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .names import STAGE2, STAGE3, STAGE4

if TYPE_CHECKING:
    import pymeshlab


@dataclass
class Boundary:
    """One polyline of a stage 3 boundary layer or a stage 4 curve layer: its points in order,
    whether it is a closed loop and the region (stage 3) or curve (stage 4) id it belongs to."""

    points: np.ndarray
    closed: bool
    region: int


def boundary_polylines(layer: pymeshlab.Mesh) -> list[Boundary]:
    """The polylines of a stage 3 boundary layer or a stage 4 curve layer (an edge mesh: one
    vertex per point, one edge per consecutive pair, region or curve id in vertex quality), in
    the layer's order.

    Each polyline follows the edges from a point with no predecessor (an open chain) or from the
    first point of a loop not yet visited (a closed loop); a point without edges is a polyline
    of one point."""
    n = layer.vertex_number()
    if n == 0:
        return []
    points = np.array(layer.vertex_matrix(), dtype=float)
    quality = (
        np.array(layer.vertex_scalar_array(), dtype=float) if layer.has_vertex_scalar() else np.full(n, -1.0)
    )
    edges = (
        np.array(layer.edge_matrix(), dtype=np.int64).reshape(-1, 2)
        if layer.edge_number()
        else np.zeros((0, 2), dtype=np.int64)
    )
    runs = _consecutive_runs(n, edges)
    if runs is not None:  # the plugin's layout: each polyline a run of consecutive vertices
        return [Boundary(points[a:b], closed, int(round(quality[a]))) for a, b, closed in runs]
    succ = np.full(n, -1, dtype=np.int64)
    pred = np.full(n, -1, dtype=np.int64)
    for a, b in edges:
        if a != b and succ[a] < 0 and pred[b] < 0:
            succ[a], pred[b] = b, a
    seen = np.zeros(n, dtype=bool)
    out: list[Boundary] = []
    starts = np.concatenate([np.flatnonzero(pred < 0), np.arange(n)])
    for s in starts:
        if seen[s]:
            continue
        chain = [int(s)]
        seen[s] = True
        while succ[chain[-1]] >= 0 and not seen[succ[chain[-1]]]:
            chain.append(int(succ[chain[-1]]))
            seen[chain[-1]] = True
        closed = len(chain) > 1 and succ[chain[-1]] == s
        out.append(Boundary(points[chain], bool(closed), int(round(quality[s]))))
    return out


def _consecutive_runs(n: int, edges: np.ndarray) -> list[tuple[int, int, bool]] | None:
    """``(start, end, closed)`` of each polyline, in the order :func:`boundary_polylines` gives
    them (open chains, then loops, each by its first vertex), when the edges join runs of
    consecutive vertices, each run at most closed by one edge from its last vertex to its first
    (what the plugin writes); None otherwise. Vectorised: layers have up to millions of points."""
    a, b = edges[:, 0], edges[:, 1]
    forward = b == a + 1
    closing = ~forward
    succ = np.full(n, -1, dtype=np.int64)
    succ[a] = b
    if len(np.unique(a)) != len(a) or len(np.unique(b)) != len(b) or np.any(a == b):
        return None
    # A run ends where the next vertex is not its successor.
    end = np.flatnonzero(succ != np.arange(1, n + 1)) + 1  # exclusive ends
    start = np.concatenate([[0], end[:-1]])
    run_of = np.repeat(np.arange(len(start)), end - start)
    # Every closing edge goes from a run's last vertex to its first.
    if not np.all(
        (run_of[a[closing]] == run_of[b[closing]])
        & (a[closing] + 1 == end[run_of[a[closing]]])
        & (b[closing] == start[run_of[a[closing]]])
    ):
        return None
    closed = np.zeros(len(start), dtype=bool)
    closed[run_of[a[closing]]] = True
    closed &= end - start > 1
    order = sorted(range(len(start)), key=lambda r: (bool(closed[r]), int(start[r])))
    return [(int(start[r]), int(end[r]), bool(closed[r])) for r in order]


@dataclass
class RawResult:
    """What stage 2 wrote: the raw region of each vertex (-1 outside), the final level set
    before noise removal (a vertex is inside where it is > 0) and the values the filter
    returned."""

    region: np.ndarray
    level_set: np.ndarray
    stats: dict[str, object]


@dataclass
class SmoothResult:
    """What stage 3 wrote: the smooth region of each vertex (-1 outside), the boundary curves and
    the values the filter returned."""

    region: np.ndarray
    boundaries: list[Boundary]
    stats: dict[str, object]


@dataclass
class CurveResult:
    """What stage 4 wrote: the curve id of each vertex (-1 off the skeleton), the smoothed
    curves (ridges for convex regions, ravines for concave ones) and the returned values."""

    curve: np.ndarray
    curves: list[Boundary]
    stats: dict[str, object]


@dataclass
class CutMesh:
    """Stage 3's mesh cut along the smooth boundaries (its ``cut_mesh`` layer): the source's
    vertices first, then the boundary points; triangles oriented as the source; and the smooth
    region of each face (-1 outside), so that the faces of a region are exactly that region
    with its smooth boundary."""

    vertices: np.ndarray
    faces: np.ndarray
    face_region: np.ndarray

    @classmethod
    def from_layer(cls, layer: pymeshlab.Mesh) -> CutMesh:
        region = np.rint(layer.face_custom_scalar_attribute_array("featreg_smooth_region"))
        return cls(
            np.array(layer.vertex_matrix(), dtype=float),
            np.array(layer.face_matrix(), dtype=np.int64),
            region.astype(np.int64),
        )

    @classmethod
    def uncut(cls, vertices: np.ndarray, faces: np.ndarray) -> CutMesh:
        """The cut mesh of a kind without regions: the mesh itself, every face outside."""
        return cls(vertices.copy(), faces.copy(), np.full(len(faces), -1, dtype=np.int64))


NO_RAW_STATS = {
    "regions": 0,
    "iterations": 0,
    "converged": True,
    "removed_regions": 0,
    "filled_holes": 0,
    "candidates": 0,
    "c1": 0.0,
    "c2": 0.0,
    "energy_initial": 0.0,
    "energy_final": 0.0,
}


NO_SMOOTH_STATS = {
    "regions": 0,
    "loops": 0,
    "energy_before": 0.0,
    "energy_after": 0.0,
    "internal_before": 0.0,
    "internal_after": 0.0,
    "external_after": 0.0,
    "removed": 0,
    "added": 0,
    "rounds": 0,
    "converged": True,
}


NO_CURVE_STATS = {"curves": 0, "junctions": 0, "total_length": 0.0, "regions": 0, "pruned_spurs": 0}


def _int_attribute(mesh: pymeshlab.Mesh, name: str) -> np.ndarray:
    return np.rint(np.array(mesh.vertex_custom_scalar_attribute_array(name))).astype(np.int64)


def _last_layer(ms: pymeshlab.MeshSet, source: int) -> pymeshlab.Mesh:
    """The layer a stage 3 or 4 filter has just added, and make ``source`` current again."""
    layer = ms.mesh(ms.mesh_number() - 1)
    ms.set_current_mesh(source)
    return layer


def _new_polylines(ms: pymeshlab.MeshSet, layers_before: int, source: int) -> list[Boundary]:
    """The polylines of the layer a stage 3 or 4 filter has just added (none if it added no
    layer); ``source`` is current again."""
    if ms.mesh_number() == layers_before:
        ms.set_current_mesh(source)
        return []
    return boundary_polylines(_last_layer(ms, source))


def raw_feature_regions(ms: pymeshlab.MeshSet, **params: float) -> RawResult:
    """Apply stage 2 to the current mesh of ``ms`` (its vertex quality = stage 1's weights of
    one kind) with ``params`` (defaults for the others) and read the result: the raw region of
    each vertex, the level set and the returned values.

    Weights equal on every vertex have no feature to separate (the filter refuses them, the
    all-stages filter skips the kind): the result then has no region, a level set of -1
    everywhere and :data:`NO_RAW_STATS`."""
    m = ms.current_mesh()
    if np.ptp(np.asarray(m.vertex_scalar_array())) == 0:
        n = m.vertex_number()
        return RawResult(np.full(n, -1, dtype=np.int64), np.full(n, -1.0), dict(NO_RAW_STATS))
    stats = dict(ms.apply_filter(STAGE2, **params) or {})
    m = ms.current_mesh()
    level_set = np.array(m.vertex_custom_scalar_attribute_array("featreg_level_set"), dtype=float)
    return RawResult(_int_attribute(m, "featreg_raw_region"), level_set, stats)


def smooth_feature_regions(ms: pymeshlab.MeshSet, **params: float) -> SmoothResult:
    """Apply stage 3 to the current mesh of ``ms`` (its vertex selection = the raw regions) with
    ``params`` (defaults for the others) and read the result: the smooth region of each vertex,
    the boundary polylines of the new layer and the returned values. The current mesh stays the
    source mesh; the boundary layer stays in ``ms``.

    An empty selection has nothing to smooth (the filter refuses it): the result then has no
    region and no boundary."""
    m = ms.current_mesh()
    if not np.any(m.vertex_selection_array()):
        return SmoothResult(np.full(m.vertex_number(), -1, dtype=np.int64), [], dict(NO_SMOOTH_STATS))
    source = ms.current_mesh_id()
    stats = dict(ms.apply_filter(STAGE3, **params) or {})
    boundaries = boundary_polylines(_last_layer(ms, source))
    region = _int_attribute(ms.current_mesh(), "featreg_smooth_region")
    return SmoothResult(region, boundaries, stats)


def feature_curves(ms: pymeshlab.MeshSet, **params: float) -> CurveResult:
    """Apply stage 4 to the current mesh of ``ms`` (its vertex selection = the regions) with
    ``params`` (defaults for the others) and read the result; nothing selected gives no curve.
    The current mesh stays the source mesh; the curve layer stays in ``ms``."""
    m = ms.current_mesh()
    if not np.any(m.vertex_selection_array()):
        return CurveResult(np.full(m.vertex_number(), -1, dtype=np.int64), [], dict(NO_CURVE_STATS))
    source = ms.current_mesh_id()
    stats = dict(ms.apply_filter(STAGE4, **params) or {})
    curves = boundary_polylines(_last_layer(ms, source))  # the same layer format as stage 3
    return CurveResult(_int_attribute(ms.current_mesh(), "featreg_curve"), curves, stats)
