"""The whole pipeline in one call: :func:`extract` runs the four stages for convex and concave
features of a mesh and returns a :class:`FeatureResult` of numpy arrays::

    import meshlab_featreg
    r = meshlab_featreg.extract("lion-head.off", preset="venus", alpha=0.3)
    r.regions["convex"]        # (n,) smooth region id per vertex, -1 outside every region
    r.curves["concave"]        # the ravines, a list of (k, 3) point arrays
    r.save("out/lion-head")    # PLY + OBJ polylines + JSON summary
    r.render("lion-head.png")  # a picture as the paper's Fig. 8

Each kind runs the four stage filters one at a time on one private ``pymeshlab.MeshSet``
(stage 1 with ``feature_kind`` set by the kind, then stages 2, 3 and 4), so that every stage is
timed on its own and the chain can be saved as a MeshLab filter script
(:meth:`FeatureResult.save_script`). The caller's mesh or MeshSet is never modified.

The helpers :func:`boundary_polylines`, :func:`smooth_feature_regions` and
:func:`feature_curves` read what stages 3 and 4 write; the demo and the gallery scripts use them.
"""
from __future__ import annotations

import json
import math
import numbers
import os
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Iterable, Mapping, Sequence, Union

import numpy as np

from .names import FILTERS, STAGE1, STAGE2, STAGE3, STAGE4
from .presets import PRESET_ORDER, preset_parameters

if TYPE_CHECKING:
    import pymeshlab
    from PIL import Image

    from .render import View

#: The stages in order: the key of each in :attr:`FeatureResult.timings` and its filter.
STAGES = (("weights", STAGE1), ("raw_regions", STAGE2), ("smooth_regions", STAGE3),
          ("curves", STAGE4))

#: The feature kinds and stage 1's ``feature_kind`` value for each.
KINDS = ("convex", "concave")
KIND_CODES = {"convex": 0, "concave": 1}
#: What stage 4 calls the curves of each kind.
CURVE_NAMES = {"convex": "ridges", "concave": "ravines"}

#: Parameters that :func:`extract` sets itself (``feature_kind`` comes from ``kinds``).
CONTROLLED = ("feature_kind",)
#: Enumerated parameters and their values.
ENUMS = {"normalization": {0: "radians (Eq. 1 as printed)", 1: "robust scale, clamped to [-1, 1]",
                           2: "typical bending, tanh to [0, 1)"}}

#: Colours of :meth:`FeatureResult.render` (as the paper's Fig. 8: red convex, blue concave).
SURFACE = (205, 205, 210)
REGION_COLORS = {"convex": (225, 60, 50), "concave": (55, 105, 225)}
BOTH_COLOR = (155, 60, 180)  # a vertex in a convex and a concave region
CURVE_COLORS = {"convex": (110, 0, 0), "concave": (0, 15, 100)}
BOUNDARY_COLORS = {"convex": (255, 200, 40), "concave": (40, 220, 220)}

MeshInput = Union[str, "os.PathLike[str]", "pymeshlab.MeshSet", "pymeshlab.Mesh",
                  Sequence[np.ndarray]]


# ----------------------------------------------------------------------- reading the layers


@dataclass
class Boundary:
    """One polyline of a stage 3 boundary layer or a stage 4 curve layer: its points in order,
    whether it is a closed loop and the region (stage 3) or curve (stage 4) id it belongs to."""

    points: np.ndarray
    closed: bool
    region: int


def boundary_polylines(layer: "pymeshlab.Mesh") -> list[Boundary]:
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
    quality = np.array(layer.vertex_scalar_array(), dtype=float) if layer.has_vertex_scalar() \
        else np.full(n, -1.0)
    edges = np.array(layer.edge_matrix(), dtype=np.int64).reshape(-1, 2) \
        if layer.edge_number() else np.zeros((0, 2), dtype=np.int64)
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
    def from_layer(cls, layer: "pymeshlab.Mesh") -> "CutMesh":
        region = np.rint(layer.face_custom_scalar_attribute_array("featreg_smooth_region"))
        return cls(np.array(layer.vertex_matrix(), dtype=float),
                   np.array(layer.face_matrix(), dtype=np.int64), region.astype(np.int64))

    @classmethod
    def uncut(cls, vertices: np.ndarray, faces: np.ndarray) -> "CutMesh":
        """The cut mesh of a kind without regions: the mesh itself, every face outside."""
        return cls(vertices.copy(), faces.copy(), np.full(len(faces), -1, dtype=np.int64))


NO_SMOOTH_STATS = {"regions": 0, "loops": 0, "energy_before": 0.0, "energy_after": 0.0,
                   "internal_before": 0.0, "internal_after": 0.0, "external_after": 0.0,
                   "removed": 0, "added": 0, "rounds": 0, "converged": True}
NO_CURVE_STATS = {"curves": 0, "junctions": 0, "total_length": 0.0, "regions": 0,
                  "pruned_spurs": 0}


def _int_attribute(mesh: "pymeshlab.Mesh", name: str) -> np.ndarray:
    return np.rint(np.array(mesh.vertex_custom_scalar_attribute_array(name))).astype(np.int64)


def _last_layer(ms: "pymeshlab.MeshSet", source: int) -> "pymeshlab.Mesh":
    """The layer a stage 3 or 4 filter has just added, and make ``source`` current again."""
    layer = ms.mesh(ms.mesh_number() - 1)
    ms.set_current_mesh(source)
    return layer


def _new_polylines(ms: "pymeshlab.MeshSet", layers_before: int,
                   source: int) -> list[Boundary]:
    """The polylines of the layer a stage 3 or 4 filter has just added (none if it added no
    layer); ``source`` is current again."""
    if ms.mesh_number() == layers_before:
        ms.set_current_mesh(source)
        return []
    return boundary_polylines(_last_layer(ms, source))


def smooth_feature_regions(ms: "pymeshlab.MeshSet", **params: float) -> SmoothResult:
    """Apply stage 3 to the current mesh of ``ms`` (its vertex selection = the raw regions) with
    ``params`` (defaults for the others) and read the result: the smooth region of each vertex,
    the boundary polylines of the new layer and the returned values. The current mesh stays the
    source mesh; the boundary layer stays in ``ms``.

    An empty selection has nothing to smooth (the filter refuses it): the result then has no
    region and no boundary."""
    m = ms.current_mesh()
    if not np.any(m.vertex_selection_array()):
        return SmoothResult(np.full(m.vertex_number(), -1, dtype=np.int64), [],
                            dict(NO_SMOOTH_STATS))
    source = ms.current_mesh_id()
    stats = dict(ms.apply_filter(STAGE3, **params) or {})
    boundaries = boundary_polylines(_last_layer(ms, source))
    region = _int_attribute(ms.current_mesh(), "featreg_smooth_region")
    return SmoothResult(region, boundaries, stats)


def feature_curves(ms: "pymeshlab.MeshSet", **params: float) -> CurveResult:
    """Apply stage 4 to the current mesh of ``ms`` (its vertex selection = the regions) with
    ``params`` (defaults for the others) and read the result; nothing selected gives no curve.
    The current mesh stays the source mesh; the curve layer stays in ``ms``."""
    m = ms.current_mesh()
    if not np.any(m.vertex_selection_array()):
        return CurveResult(np.full(m.vertex_number(), -1, dtype=np.int64), [],
                           dict(NO_CURVE_STATS))
    source = ms.current_mesh_id()
    stats = dict(ms.apply_filter(STAGE4, **params) or {})
    curves = boundary_polylines(_last_layer(ms, source))  # the same layer format as stage 3
    return CurveResult(_int_attribute(ms.current_mesh(), "featreg_curve"), curves, stats)


# ------------------------------------------------------------------------------- parameters


_defaults: dict[str, dict[str, bool | int | float]] | None = None


def _clean(value: Any) -> bool | int | float:
    """A parameter value as a plain int or float; pymeshlab reports floats as float32, so
    0.4 comes back as 0.4000000059604645: keep 7 significant digits."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, numbers.Integral):
        return int(value)
    return float(f"{float(value):.7g}")


def filter_defaults() -> dict[str, dict[str, bool | int | float]]:
    """Every filter's parameters (:data:`names.FILTERS`) and their default values, read from the
    plugin (loaded if needed): ``{filter name: {parameter: default}}``."""
    global _defaults
    if _defaults is None:
        import pymeshlab

        from .plugin import load

        load()
        ms = pymeshlab.MeshSet()  # defaults may depend on the mesh: none of ours do
        ms.add_mesh(pymeshlab.Mesh(np.eye(3), np.array([[0, 1, 2]])))
        _defaults = {name: {p: _clean(v) for p, v in ms.filter_parameter_values(name).items()}
                     for name in FILTERS}
    return {name: dict(values) for name, values in _defaults.items()}


def stage_parameters() -> dict[str, dict[str, int | float]]:
    """Each stage filter's parameters and their default values, read from the plugin (loaded
    if needed): ``{filter name: {parameter: default}}`` in pipeline order, without the
    parameters :func:`extract` sets itself (:data:`CONTROLLED`)."""
    defaults = filter_defaults()
    return {name: {p: v for p, v in defaults[name].items() if p not in CONTROLLED} for _, name in STAGES}


def parameter_names() -> list[str]:
    """The names :func:`extract` accepts as keyword parameters, in pipeline order."""
    return [p for values in stage_parameters().values() for p in values]


def parameter_stage(name: str) -> str:
    """The stage filter that takes the parameter ``name``."""
    for stage, values in stage_parameters().items():
        if name in values:
            return stage
    raise _unknown_parameter(name)


def _unknown_parameter(name: str) -> ValueError:
    if name in CONTROLLED:
        return ValueError(f"{name}: set by the 'kinds' argument, not as a parameter")
    return ValueError(f"{name}: unknown parameter; valid parameters: "
                      f"{', '.join(parameter_names())}")


def _check_value(name: str, value: Any, default: int | float) -> int | float:
    if isinstance(default, bool):  # a switch: True/False, or 1/0 as a script or command line has it
        if isinstance(value, (bool, np.bool_)) or (isinstance(value, numbers.Integral) and value in (0, 1)):
            return bool(value)
        raise TypeError(f"{name} must be True or False, got {value!r}")
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a number, got {value!r}")
    if not math.isfinite(float(value)):
        raise ValueError(f"{name} must be finite, got {value!r}")
    if isinstance(default, int):
        if float(value) != int(value):
            raise ValueError(f"{name} must be an integer, got {value!r}")
        value = int(value)
        if not -2**31 <= value < 2**31:  # the filters' integers are 32 bits
            raise ValueError(f"{name} must be between {-2**31} and {2**31 - 1}, got {value!r}")
        if name in ENUMS and value not in ENUMS[name]:
            choices = ", ".join(f"{k} ({v})" for k, v in ENUMS[name].items())
            raise ValueError(f"{name} must be one of {choices}, got {value!r}")
        return value
    return float(value)


def resolve_parameters(preset: str | None = None, **params: Any) -> dict[str, int | float]:
    """Every stage parameter's value for :func:`extract`: the filters' defaults, replaced by the
    preset's seven Table 2 values (if ``preset`` is given), replaced by ``params``. Raises
    ``ValueError`` naming an unknown parameter (and listing the valid ones), a value that is
    not a finite number (or not an integer where one is needed), or an unknown preset."""
    defaults = {p: v for values in stage_parameters().values() for p, v in values.items()}
    resolved = dict(defaults)
    if preset is not None:
        if not isinstance(preset, str):
            raise ValueError(f"preset must be a string, got {preset!r}")
        if preset.strip().lower() != "custom":
            resolved.update(preset_parameters(preset))
    for name, value in params.items():
        if name not in defaults:
            raise _unknown_parameter(name)
        resolved[name] = _check_value(name, value, defaults[name])
    return resolved


def _preset_key(preset: str | None) -> str | None:
    if preset is None or preset.strip().lower() == "custom":
        return None
    key = preset.strip().lower().replace(" ", "_").replace("-", "_")
    return key if key in PRESET_ORDER else None


def _check_kinds(kinds: str | Iterable[str]) -> tuple[str, ...]:
    if isinstance(kinds, str):
        items = [k.strip() for k in kinds.split(",")]
    else:
        try:
            items = list(kinds)
        except TypeError:
            raise ValueError(f"kinds must be 'convex', 'concave' or both, got {kinds!r}") from None
    out: list[str] = []
    for k in items:
        if not isinstance(k, str) or k.strip().lower() not in KIND_CODES:
            raise ValueError(f"kinds: {k!r} is not a feature kind; choose from convex, concave")
        k = k.strip().lower()
        if k in out:
            raise ValueError(f"kinds: {k!r} is given twice")
        out.append(k)
    if not out:
        raise ValueError("kinds must name at least one feature kind (convex, concave)")
    return tuple(out)


# ------------------------------------------------------------------------------ mesh input


def _mesh_arrays(mesh: Sequence[Any]) -> tuple[np.ndarray, np.ndarray]:
    if len(mesh) != 2:
        raise ValueError(f"mesh as arrays must be a (vertices, faces) pair, got {len(mesh)} items")
    try:
        v = np.asarray(mesh[0], dtype=float)
        f_raw = np.asarray(mesh[1])
    except (TypeError, ValueError) as e:
        raise ValueError(f"mesh: vertices and faces must be numeric arrays ({e})") from None
    if v.ndim != 2 or v.shape[1] != 3 or len(v) == 0:
        raise ValueError(f"mesh: vertices must have shape (n, 3) with n > 0, got {v.shape}")
    if not np.all(np.isfinite(v)):
        raise ValueError("mesh: vertices must be finite (no NaN or infinity)")
    if f_raw.ndim != 2 or f_raw.shape[1] != 3 or len(f_raw) == 0:
        raise ValueError(f"mesh: faces must have shape (m, 3) with m > 0, got {f_raw.shape}")
    if not (np.issubdtype(f_raw.dtype, np.integer)
            or (np.issubdtype(f_raw.dtype, np.floating) and np.all(f_raw == np.rint(f_raw)))):
        raise ValueError(f"mesh: faces must hold integer vertex indices, got {f_raw.dtype}")
    f = f_raw.astype(np.int64)
    if f.min() < 0 or f.max() >= len(v):
        raise ValueError(f"mesh: faces refer to vertices outside 0..{len(v) - 1}")
    return v, f.astype(np.int32)


def load_mesh_file(ms: "pymeshlab.MeshSet", path: str | os.PathLike[str], what: str) -> None:
    """``ms.load_new_mesh`` on the absolute path of ``path``, with the process's working folder
    restored afterwards: pymeshlab leaves it in the mesh's folder when a load fails, which would
    move every later relative path. Raises ValueError starting with ``what`` when the file cannot
    be read."""
    import pymeshlab

    here = os.getcwd()
    try:
        ms.load_new_mesh(str(Path(path).resolve()))
    except pymeshlab.PyMeshLabException as e:
        raise ValueError(f"{what}: {_one_line(e)}") from None
    finally:
        os.chdir(here)


def _load(mesh: MeshInput) -> tuple["pymeshlab.MeshSet", str, str | None]:
    """A private MeshSet holding a copy of ``mesh`` (compacted) as its only mesh, the mesh's
    name and the source file (None for a MeshSet or arrays)."""
    import pymeshlab

    ms = pymeshlab.MeshSet()
    source: str | None = None
    if isinstance(mesh, (str, os.PathLike)):
        path = Path(mesh)
        if not path.is_file():
            raise ValueError(f"mesh: file {path} does not exist" if not path.exists()
                             else f"mesh: {path} is not a file")
        load_mesh_file(ms, path, f"mesh: cannot read {path}")
        name, source = path.stem, str(path)
    elif isinstance(mesh, pymeshlab.MeshSet):
        if mesh.mesh_number() == 0:
            raise ValueError("mesh: the MeshSet holds no mesh")
        m = mesh.current_mesh()
        name = Path(m.label()).stem or "mesh"
        ms.add_mesh(m, name)  # a copy: the caller's MeshSet is left as it is
    elif isinstance(mesh, pymeshlab.Mesh):
        name = Path(mesh.label()).stem or "mesh"
        ms.add_mesh(mesh, name)
    elif isinstance(mesh, (tuple, list)):
        v, f = _mesh_arrays(mesh)
        name = "mesh"
        ms.add_mesh(pymeshlab.Mesh(v, f), name)
    elif hasattr(mesh, "vertices") and hasattr(mesh, "faces"):  # trimesh.Trimesh and the like
        v, f = _mesh_arrays((mesh.vertices, mesh.faces))
        name = str(getattr(mesh, "metadata", {}).get("file_name", "") or "mesh")
        name = Path(name).stem or "mesh"
        ms.add_mesh(pymeshlab.Mesh(v, f), name)
    else:
        raise TypeError("mesh must be a file path, a pymeshlab.MeshSet, a pymeshlab.Mesh, an object "
                        "with vertices and faces (a trimesh.Trimesh) or a (vertices, faces) pair of "
                        f"arrays, got {type(mesh).__name__}")
    m = ms.current_mesh()
    m.compact()
    if m.vertex_number() == 0 or m.face_number() == 0:
        raise ValueError(f"mesh {name} has no triangles (the pipeline needs a triangle mesh)")
    return ms, name, source


def _one_line(e: BaseException) -> str:
    """An exception's message on one line (pymeshlab's span several lines)."""
    return " ".join(str(e).split()) or type(e).__name__


def recover_after_failure(ms: "pymeshlab.MeshSet") -> None:
    """Apply a harmless filter (Select None) after a filter of ``ms`` has failed.

    pymeshlab 2025.7 leaves its log connected to a MeshSet whose filter raised; once that
    MeshSet is gone, the next mesh loaded anywhere in the process crashes (PyMeshLab issue
    #384). A filter that succeeds on the same MeshSet resets the connection."""
    try:
        if ms.mesh_number() > 0:
            ms.set_selection_none()
    except Exception:  # nothing better to do: the caller reports the first failure
        pass


def _filter_error(e: Exception, stage: str, given: Mapping[str, Any], name: str) -> ValueError:
    """A stage filter's refusal as a ``ValueError`` that names the argument at fault: a
    parameter given by the caller if the message names it, else the mesh."""
    detail = _one_line(e)
    if "Details:" in detail:
        detail = detail.split("Details:", 1)[1].strip()
    # The filters' messages about a parameter start with its name ("alpha must be ...",
    # "max_iterations: the iteration cap ..."), after the filter's name that the plugin puts in
    # front of some: such a message is the parameter's.
    starts = [0] + [i + 2 for i in range(len(detail)) if detail.startswith(": ", i)]
    for start in starts:
        rest = detail[start:]
        first = rest.replace(",", " ").replace(":", " ").split()[:1]
        if first and first[0] in stage_parameters()[stage]:
            return ValueError(rest)  # it starts with the parameter's name already
    words = set(detail.replace("(", " ").replace(")", " ").replace(":", " ").split())
    for p in given:
        if p in words and parameter_stage(p) == stage:
            return ValueError(f"{p}: {detail}")
    return ValueError(f"mesh {name}: {detail}")


# ---------------------------------------------------------------------------------- result


def _distinct(ids: np.ndarray) -> int:
    """How many ids >= 0 occur."""
    return int(np.unique(ids[ids >= 0]).size)


def _closed(points: np.ndarray) -> bool:
    return len(points) > 2 and bool(np.array_equal(points[0], points[-1]))


def _as_arrays(polylines: list[Boundary]) -> list[np.ndarray]:
    """Point arrays, a closed loop with its first point repeated at its end."""
    return [np.vstack([b.points, b.points[:1]]) if b.closed else b.points for b in polylines]


@dataclass
class FeatureResult:
    """The result of :func:`extract` on one mesh.

    Per kind (the keys are the kinds extracted, ``"convex"`` and/or ``"concave"``):
    ``weights`` (n,) float, stage 1; ``raw_regions`` (n,) int, stage 2 region id or -1;
    ``regions`` (n,) int, stage 3 smooth region id or -1; ``boundaries`` list of (k, 3) arrays,
    the smooth regions' boundary polylines in the order of stage 3's layer (a closed loop ends
    with its first point repeated, an open chain ends on the mesh border), with
    ``boundary_regions`` the region id of each; ``curves`` list of (k, 3) arrays, stage 4's
    ridges (convex) or ravines (concave), likewise; ``curve_ids`` (n,) int, the curve id of the
    skeleton vertices or -1; ``cut_meshes`` (only with ``cut_mesh=True``) the mesh cut along the
    smooth boundaries (:class:`CutMesh`); ``stats`` the values each stage filter returned (None for a stage
    that did not run: no feature of the kind at all, or no region).

    ``vertices`` (n, 3) and ``faces`` (m, 3) are the mesh the arrays index (the input, compacted);
    ``params`` every stage parameter's value; ``timings`` seconds per stage (``weights``,
    ``raw_regions``, ``smooth_regions``, ``curves``: the filter's run time summed over the kinds)
    and ``kind_timings`` the same per kind; ``script`` the chain run, as a MeshLab filter script
    (.mlx text).
    """

    name: str
    vertices: np.ndarray
    faces: np.ndarray
    kinds: tuple[str, ...]
    params: dict[str, int | float]
    preset: str | None = None
    source: str | None = None
    weights: dict[str, np.ndarray] = field(default_factory=dict)
    raw_regions: dict[str, np.ndarray] = field(default_factory=dict)
    regions: dict[str, np.ndarray] = field(default_factory=dict)
    boundaries: dict[str, list[np.ndarray]] = field(default_factory=dict)
    boundary_regions: dict[str, list[int]] = field(default_factory=dict)
    curves: dict[str, list[np.ndarray]] = field(default_factory=dict)
    curve_ids: dict[str, np.ndarray] = field(default_factory=dict)
    cut_meshes: dict[str, CutMesh] = field(default_factory=dict)
    stats: dict[str, dict[str, dict[str, Any] | None]] = field(default_factory=dict)
    timings: dict[str, float] = field(default_factory=dict)
    kind_timings: dict[str, dict[str, float]] = field(default_factory=dict)
    script: str = ""

    # --------------------------------------------------------------------------- summaries

    def __repr__(self) -> str:
        """One line: the mesh, its size and per kind the regions and curves."""
        kinds = ", ".join(f"{kind}: {int(self.regions[kind].max()) + 1 if kind in self.regions else 0} "
                          f"regions, {len(self.curves.get(kind, []))} {CURVE_NAMES[kind]}"
                          for kind in self.kinds)
        return (f"<FeatureResult {self.name!r}: {len(self.vertices)} vertices, {len(self.faces)} faces; "
                f"{kinds}>")

    def counts(self) -> dict[str, dict[str, int | float]]:
        """Per kind: raw and smooth regions, vertices in them, boundary polylines, curves,
        junctions and the curves' total length (mesh units)."""
        out: dict[str, dict[str, int | float]] = {}
        for kind in self.kinds:
            curves = self.stats[kind].get("curves") or {}
            out[kind] = {
                "raw_regions": _distinct(self.raw_regions[kind]),
                "raw_region_vertices": int(np.count_nonzero(self.raw_regions[kind] >= 0)),
                "regions": _distinct(self.regions[kind]),
                "region_vertices": int(np.count_nonzero(self.regions[kind] >= 0)),
                "boundaries": len(self.boundaries[kind]),
                "curves": len(self.curves[kind]),
                "junctions": int(curves.get("junctions", 0)),
                "curve_length": float(curves.get("total_length", 0.0)),
            }
        return out

    def summary(self) -> dict[str, Any]:
        """What :meth:`save` writes as JSON: mesh, kinds, preset, parameters, counts, timings
        and every stage filter's returned values."""
        def plain(x: Any) -> Any:
            if isinstance(x, dict):
                return {str(k): plain(v) for k, v in x.items()}
            if isinstance(x, (bool, np.bool_)):
                return bool(x)
            if isinstance(x, numbers.Integral):
                return int(x)
            if isinstance(x, numbers.Real):
                return float(x)
            return x if x is None or isinstance(x, str) else str(x)

        return {"mesh": self.name, "source": self.source, "vertices": int(len(self.vertices)),
                "faces": int(len(self.faces)), "kinds": list(self.kinds), "preset": self.preset,
                "params": plain(self.params), "counts": self.counts(),
                "timings": plain(self.timings), "kind_timings": plain(self.kind_timings),
                "stats": plain(self.stats)}

    # ------------------------------------------------------------------------------ files

    def vertex_properties(self) -> dict[str, np.ndarray]:
        """The per-vertex results as :meth:`save` writes them into the PLY file: ``quality``
        (the first kind's weight, which MeshLab shows as vertex quality), then per kind
        ``<kind>_weight``, ``<kind>_raw_region``, ``<kind>_smooth_region`` and ``<kind>_curve``
        (region and curve ids, -1 for none, as int32: the PLY gets int properties for them)."""
        props = {"quality": self.weights[self.kinds[0]]}
        for kind in self.kinds:
            props[f"{kind}_weight"] = self.weights[kind]
        for what, field_ in (("raw_region", self.raw_regions), ("smooth_region", self.regions)):
            for kind in self.kinds:
                props[f"{kind}_{what}"] = field_[kind].astype(np.int32)
        for kind in self.kinds:
            props[f"{kind}_curve"] = self.curve_ids[kind].astype(np.int32)
        return props

    def save(self, path_prefix: str | os.PathLike[str], summary: bool = True,
             polylines: str = "obj") -> list[Path]:
        """Write the results next to ``path_prefix`` (its folder is created) and return the
        paths written:

        - ``<prefix>_features.ply``: the mesh with every per-vertex result as its own property
          (:meth:`vertex_properties`: weights double, ids int); binary PLY that MeshLab reads;
        - ``<prefix>_<kind>_boundaries.obj`` per kind: the smooth regions' boundaries, and
          ``<prefix>_ridges.obj`` / ``<prefix>_ravines.obj``: the feature curves, as OBJ
          polylines (``v`` lines and one ``l a b`` line per segment, each polyline after a
          ``# polyline <id> closed|open`` comment with its region or curve id); with
          ``polylines="ply"`` the same as ``.ply`` edge meshes (:func:`io.write_ply_polylines`:
          MeshLab, pymeshlab and trimesh read every segment; trimesh ignores OBJ lines);
        - ``<prefix>_<kind>_regions_cut.ply`` per kind with a cut mesh (``cut_mesh=True``): the
          mesh cut along the smooth boundaries, the face's region as the int face property
          ``smooth_region`` and the faces coloured by region;
        - ``<prefix>_summary.json`` (unless ``summary`` is False): :meth:`summary`.

        :func:`read_result` reads them back.
        """
        from .io import write_obj_polylines, write_ply, write_ply_polylines, write_text_atomic

        prefix = Path(path_prefix)
        if not prefix.name:
            raise ValueError(f"path_prefix must end with a file name prefix, got {path_prefix!r}")
        writers = {"obj": write_obj_polylines, "ply": write_ply_polylines}
        if polylines not in writers:
            raise ValueError(f"polylines must be 'obj' or 'ply', got {polylines!r}")
        prefix.parent.mkdir(parents=True, exist_ok=True)

        def named(suffix: str) -> Path:
            return prefix.with_name(prefix.name + suffix)

        ply = named("_features.ply")
        write_ply(ply, self.vertices, self.faces, self.vertex_properties())
        paths = [ply]
        files = [(f"_{k}_boundaries.{polylines}", self.boundaries[k], self.boundary_regions[k]) for k in self.kinds]
        files += [(f"_{CURVE_NAMES[k]}.{polylines}", self.curves[k], range(len(self.curves[k]))) for k in self.kinds]
        for suffix, lines, ids in files:
            closed = [_closed(p) for p in lines]
            path = named(suffix)
            writers[polylines](path, [p[:-1] if c else p for p, c in zip(lines, closed)], closed, list(ids))
            paths.append(path)
        for kind, cut in self.cut_meshes.items():
            path = named(f"_{kind}_regions_cut.ply")
            colors = np.where((cut.face_region >= 0)[:, None], REGION_COLORS[kind], SURFACE)
            write_ply(path, cut.vertices, cut.faces, face_properties={"smooth_region": cut.face_region.astype(np.int32)},
                      face_colors=colors.astype(np.uint8))
            paths.append(path)
        if summary:
            path = named("_summary.json")
            write_text_atomic(path, json.dumps(self.summary(), indent=2) + "\n")
            paths.append(path)
        return paths

    def save_script(self, path: str | os.PathLike[str]) -> Path:
        """Write the filter chain that ran (:attr:`script`) as a MeshLab ``.mlx`` filter script;
        MeshLab (Filters > Show current filter script > Open) and pymeshlab
        (``load_filter_script``) replay it on another mesh with the plugin loaded. Stages that
        did not run (a kind without any feature or region) are not in it."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        from .io import write_text_atomic

        return write_text_atomic(path, self.script)

    # ---------------------------------------------------------------------------- pictures

    def vertex_colors(self) -> np.ndarray:
        """Per-vertex RGB (uint8, (n, 3)): the regions red (convex) and blue (concave) as the
        paper's Fig. 8, purple where both overlap, grey elsewhere."""
        rgb = np.tile(np.array(SURFACE, dtype=np.uint8), (len(self.vertices), 1))
        inside = {k: self.regions[k] >= 0 if k in self.regions else
                  np.zeros(len(self.vertices), dtype=bool) for k in KINDS}
        for kind in KINDS:
            rgb[inside[kind]] = REGION_COLORS[kind]
        rgb[inside["convex"] & inside["concave"]] = BOTH_COLOR
        return rgb

    def image(self, view: "View" = None, size: int | tuple[int, int] = 900,
              boundaries: bool = False, shading: str = "smooth",
              line_width: float | None = None, caption: bool | str = False) -> "Image.Image":
        """The picture :meth:`render` writes, as a ``PIL.Image``."""
        from .render import Overlay, auto_view, render_grid, render_image

        width, height = _size(size)
        lines: list[np.ndarray] = []
        colors: list[tuple[int, int, int]] = []
        if boundaries:
            for kind in self.kinds:
                lines += self.boundaries[kind]
                colors += [BOUNDARY_COLORS[kind]] * len(self.boundaries[kind])
        for kind in self.kinds:
            lines += self.curves[kind]
            colors += [CURVE_COLORS[kind]] * len(self.curves[kind])
        if line_width is None:
            line_width = max(1.5, 2.4 * min(width, height) / 700.0)
        if view is None:  # the side that shows the features: faces touching a region or a curve
            marked = np.zeros(len(self.vertices), dtype=bool)
            for kind in self.kinds:
                marked |= (self.regions[kind] >= 0) | (self.curve_ids[kind] >= 0)
            view = auto_view(self.vertices, self.faces, feature_faces=marked[self.faces].any(axis=1))
        # With the cut meshes, the regions with their exact smooth borders; else per vertex.
        overlays = [Overlay(cut.vertices, cut.faces[cut.face_region >= 0], REGION_COLORS[kind],
                            BOTH_COLOR if i else None)
                    for i, (kind, cut) in enumerate(self.cut_meshes.items())]
        surface = np.tile(np.array(SURFACE, dtype=np.uint8), (len(self.vertices), 1)) if overlays \
            else self.vertex_colors()
        try:
            picture = render_image(self.vertices, self.faces, surface, overlays=overlays,
                                   polylines=lines, polyline_colors=colors, view=view,
                                   size=(width, height), shading=shading, fit="tight",
                                   line_width=line_width)
        except (TypeError, ValueError) as e:
            if "shading" in str(e):
                raise ValueError(str(e)) from None
            raise ValueError(f"view: {e}") from None
        if not caption:
            return picture
        text = caption if isinstance(caption, str) else self.caption()
        with tempfile.TemporaryDirectory() as tmp:
            path = render_grid(Path(tmp) / "picture.png", [picture], columns=1, labels=[text],
                               font_size=max(12, round(max(width, height) / 36)))
            from PIL import Image

            with Image.open(path) as im:
                return im.convert("RGB")

    def caption(self) -> str:
        """Two lines: the mesh and the region and curve counts per kind."""
        c = self.counts()
        parts = [f"{c[k]['regions']} {k} regions, {c[k]['curves']} {CURVE_NAMES[k]}"
                 for k in self.kinds]
        return f"{self.name}: {len(self.vertices)} vertices\n" + "; ".join(parts)

    def render(self, path: str | os.PathLike[str], view: "View" = None,
               size: int | tuple[int, int] = 900, boundaries: bool = False,
               shading: str = "smooth", line_width: float | None = None,
               caption: bool | str = False) -> Path:
        """Write a PNG picture of the shaded mesh, its regions coloured as the paper's Fig. 8
        (convex red, concave blue, both purple, the rest grey) and the curves drawn over it
        (ridges dark red, ravines dark blue; with ``boundaries`` the regions' boundaries as well,
        darker), without a display or GPU (:mod:`meshlab_featreg.render`). With the cut meshes
        (``extract(..., cut_mesh=True)``) the regions are drawn with their exact smooth borders,
        otherwise as per-vertex colours, whose borders blend over a triangle.

        view: None (automatic: the axis or diagonal direction, of the world's or the surface's
        principal axes, that shows most of the surface and of its regions and curves),
        ``(azimuth, elevation)`` in degrees or a mapping with ``direction`` and ``up`` vectors
        (see :data:`meshlab_featreg.render.View`); size: pixels, one number (square) or
        ``(width, height)``; shading: ``"smooth"`` or ``"flat"`` (better for CAD parts);
        line_width: pixels (default grows with the size); caption: True for the counts under
        the picture, or a text. Returns the path."""
        path = Path(path)
        if path.suffix.lower() != ".png":
            raise ValueError(f"path must end with .png, got {str(path)!r}")
        img = self.image(view=view, size=size, boundaries=boundaries, shading=shading,
                         line_width=line_width, caption=caption)
        path.parent.mkdir(parents=True, exist_ok=True)
        from .io import atomic_path

        with atomic_path(path) as tmp:
            img.save(tmp, format="PNG")
        return path


def read_result(path_prefix: str | os.PathLike[str]) -> FeatureResult:
    """The :class:`FeatureResult` that :meth:`FeatureResult.save` wrote at ``path_prefix``: the
    mesh and every per-vertex result from ``<prefix>_features.ply``, the boundaries and curves
    (with their region and curve ids) from the OBJ files (or the PLY ones of
    ``save(polylines="ply")``), and the parameters, counts, timings
    and stage values from ``<prefix>_summary.json``. ``script`` is empty (save the chain with
    :meth:`FeatureResult.save_script`). Raises ValueError naming a missing file."""
    from .io import read_obj_polylines, read_ply, read_ply_elements, read_ply_polylines

    prefix = Path(path_prefix)

    def named(suffix: str) -> Path:
        path = prefix.with_name(prefix.name + suffix)
        if not path.is_file():
            raise ValueError(f"path_prefix: {path} is missing (FeatureResult.save writes it)")
        return path

    summary = json.loads(named("_summary.json").read_text(encoding="utf-8"))
    vertices, faces, props = read_ply(named("_features.ply"))
    kinds = tuple(summary["kinds"])
    result = FeatureResult(summary["mesh"], vertices, faces, kinds, summary["params"],
                           summary["preset"], summary["source"])
    result.timings, result.kind_timings = summary["timings"], summary["kind_timings"]
    result.stats = summary["stats"]

    def polylines(stem: str) -> tuple[list[np.ndarray], list[int]]:
        ply = prefix.with_name(prefix.name + stem + ".ply")  # save(polylines="ply")
        read = read_ply_polylines(ply) if ply.is_file() else read_obj_polylines(named(stem + ".obj"))
        return ([np.vstack([p, p[:1]]) if closed else p for p, closed, _ in read],
                [tag for _, _, tag in read])

    for kind in kinds:
        result.weights[kind] = props[f"{kind}_weight"]
        result.raw_regions[kind] = props[f"{kind}_raw_region"].astype(np.int64)
        result.regions[kind] = props[f"{kind}_smooth_region"].astype(np.int64)
        result.curve_ids[kind] = props[f"{kind}_curve"].astype(np.int64)
        result.boundaries[kind], result.boundary_regions[kind] = \
            polylines(f"_{kind}_boundaries")
        result.curves[kind], _ = polylines(f"_{CURVE_NAMES[kind]}")
        if summary["params"].get("cut_mesh"):
            cut_v, cut_f, _, face_props = read_ply_elements(named(f"_{kind}_regions_cut.ply"))
            result.cut_meshes[kind] = CutMesh(cut_v, cut_f, face_props["smooth_region"].astype(np.int64))
    return result


def _size(size: int | tuple[int, int]) -> tuple[int, int]:
    if isinstance(size, numbers.Integral) and not isinstance(size, bool):
        w = h = int(size)
    else:
        try:
            w, h = (int(x) for x in size)  # type: ignore[union-attr]
        except (TypeError, ValueError):
            raise ValueError(f"size must be a number of pixels or (width, height), "
                             f"got {size!r}") from None
    if not (16 <= w <= 16384 and 16 <= h <= 16384):
        raise ValueError(f"size must be 16 to 16384 pixels, got {size!r}")
    return w, h


# --------------------------------------------------------------------------------- extract


def extract(mesh: MeshInput, kinds: str | Iterable[str] = KINDS, preset: str | None = None,
            **params: Any) -> FeatureResult:
    """Run the four stages for each kind of feature on ``mesh`` and return the results.

    mesh: a mesh file (any format MeshLab reads), a ``pymeshlab.MeshSet`` (its current mesh; a
    copy is used, the MeshSet is not changed), a ``pymeshlab.Mesh``, or a ``(vertices, faces)``
    pair of arrays ((n, 3) float, (m, 3) int; the results index these vertices).
    kinds: ``"convex"`` (ridges), ``"concave"`` (ravines), both (a sequence or a comma-separated
    string); they run in the order given.
    preset: a row of the paper's Table 2 (``buddha_head``, ``venus``, ``female``, ``male``, see
    :mod:`meshlab_featreg.presets`) giving ``threshold``, ``lambda1``, ``lambda2``, ``nu``,
    ``dt``, ``alpha`` and ``omega``; None or ``"custom"``: the filters' defaults (the Buddha
    row). params: any stage filter parameter by its name (:func:`parameter_names`); explicit
    params override the preset's values.

    Per kind: stage 1 (feature weights), stage 2 (raw regions), stage 3 (smooth regions and
    their boundaries), stage 4 (curves), each filter on its own and timed. A kind without any
    feature (all its weights equal, e.g. no concave edge on a convex solid) skips stages 2-4,
    and one whose stage 2 finds no region skips stages 3-4: its regions are all -1 and it has
    no boundary and no curve.

    Raises ``ValueError`` naming the argument at fault: ``mesh`` (missing or unreadable file,
    no triangles, or a mesh the filters refuse, with the MeshLab filter that repairs it),
    ``kinds``, ``preset`` or the parameter (unknown name, bad value).
    """
    import pymeshlab

    from .plugin import load

    load()
    kinds_ = _check_kinds(kinds)
    resolved = resolve_parameters(preset, **params)
    given = dict(params)
    if _preset_key(preset) is not None:
        given.update(preset_parameters(preset))  # type: ignore[arg-type]
    per_stage = {stage: {p: resolved[p] for p in values}
                 for stage, values in stage_parameters().items()}
    ms, name, source = _load(mesh)
    m = ms.current_mesh()
    result = FeatureResult(name, np.array(m.vertex_matrix(), dtype=float),
                           np.array(m.face_matrix(), dtype=np.int64), kinds_, resolved,
                           _preset_key(preset), source)
    result.timings = {key: 0.0 for key, _ in STAGES}
    n = m.vertex_number()
    source_id = ms.current_mesh_id()

    def run(kind: str, stage: str, **extra: Any) -> dict[str, Any]:
        ms.set_current_mesh(source_id)
        start = time.perf_counter()
        try:
            out = ms.apply_filter(stage, **per_stage[stage], **extra)
        except pymeshlab.PyMeshLabException as e:
            recover_after_failure(ms)
            raise _filter_error(e, stage, given, name) from None
        seconds = time.perf_counter() - start
        key = next(k for k, s in STAGES if s == stage)
        result.timings[key] += seconds
        result.kind_timings[kind][key] = seconds
        return dict(out or {})

    for kind in kinds_:
        result.kind_timings[kind] = {key: 0.0 for key, _ in STAGES}
        stats: dict[str, dict[str, Any] | None] = {key: None for key, _ in STAGES}
        result.stats[kind] = stats
        none = np.full(n, -1, dtype=np.int64)
        result.raw_regions[kind], result.regions[kind], result.curve_ids[kind] = \
            none, none.copy(), none.copy()
        result.boundaries[kind], result.boundary_regions[kind], result.curves[kind] = [], [], []

        stats["weights"] = run(kind, STAGE1, feature_kind=KIND_CODES[kind])
        weights = np.array(ms.current_mesh().vertex_scalar_array(), dtype=float)
        result.weights[kind] = weights
        if resolved.get("cut_mesh"):  # replaced below when the kind has regions
            result.cut_meshes[kind] = CutMesh.uncut(result.vertices, result.faces)
        if np.ptp(weights) == 0:  # nothing of this kind at all: stage 2 has nothing to separate
            continue
        stats["raw_regions"] = run(kind, STAGE2)
        result.raw_regions[kind] = _int_attribute(ms.current_mesh(), "featreg_raw_region")
        if not np.any(ms.current_mesh().vertex_selection_array()):
            continue  # no region: stages 3 and 4 have nothing to work on
        layers = ms.mesh_number()
        stats["smooth_regions"] = run(kind, STAGE3)
        if resolved.get("cut_mesh"):  # the cut layer comes first, the boundaries last
            result.cut_meshes[kind] = CutMesh.from_layer(ms.mesh(ms.mesh_number() - 2))
        boundaries = _new_polylines(ms, layers, source_id)
        result.regions[kind] = _int_attribute(ms.current_mesh(), "featreg_smooth_region")
        result.boundaries[kind] = _as_arrays(boundaries)
        result.boundary_regions[kind] = [b.region for b in boundaries]
        if not np.any(ms.current_mesh().vertex_selection_array()):
            continue
        layers = ms.mesh_number()
        stats["curves"] = run(kind, STAGE4)
        result.curves[kind] = _as_arrays(_new_polylines(ms, layers, source_id))
        result.curve_ids[kind] = _int_attribute(ms.current_mesh(), "featreg_curve")

    with tempfile.TemporaryDirectory() as tmp:
        script = Path(tmp) / "chain.mlx"
        ms.save_filter_script(str(script))
        result.script = script.read_text(encoding="utf-8")
    return result
