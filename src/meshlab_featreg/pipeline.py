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

Reading the layers is :mod:`meshlab_featreg.layers`, the parameters :mod:`meshlab_featreg.parameters`,
the result :mod:`meshlab_featreg.result`.
"""
from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any, Iterable, Mapping, Sequence, Union

import numpy as np

from .layers import CutMesh, _int_attribute, _new_polylines
from .names import KIND_CODES, KINDS, STAGE1, STAGE2, STAGE3, STAGE4, STAGES
from .parameters import (
    _check_kinds,
    _preset_key,
    parameter_stage,
    resolve_parameters,
    stage_parameters,
)
from .presets import preset_parameters
from .result import FeatureResult, _as_arrays

if TYPE_CHECKING:
    import pymeshlab



MeshInput = Union[str, "os.PathLike[str]", "pymeshlab.MeshSet", "pymeshlab.Mesh",
                  Sequence[np.ndarray]]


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
