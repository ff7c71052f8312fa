"""The whole pipeline in one call: :func:`extract` runs the four stages for convex and concave
features of a mesh and returns a :class:`FeatureResult` of numpy arrays::

    import meshlab_featreg
    r = meshlab_featreg.extract("lion-head.off", preset="venus", alpha=0.3)
    r.regions["convex"]        # (n,) smooth region id per vertex, -1 outside every region
    r.curves["concave"]        # the ravines, a list of (k, 3) point arrays
    r.by_kind["concave"]       # everything of one kind (a KindResult)
    r.save("out/lion-head")    # PLY + OBJ polylines + JSON summary
    r.render("lion-head.png")  # a picture as the paper's Fig. 8

The all-stages filter runs on a private copy of the mesh in a ``pymeshlab.MeshSet`` of its own
(the caller's mesh or MeshSet is never modified); its per-kind attributes, layers and returned
values (each stage's values and seconds per kind) fill a :class:`KindResult` per kind, and the
filter with every value can be saved as a MeshLab filter script
(:meth:`FeatureResult.save_script`).

Reading the layers is :mod:`meshlab_featreg.layers`, the parameters :mod:`meshlab_featreg.parameters`,
the result :mod:`meshlab_featreg.result`.
"""

from __future__ import annotations

import dataclasses
import os
import re
import tempfile
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Union
from xml.etree import ElementTree

import numpy as np

from . import analysis
from .layers import CutMesh, _int_attribute, boundary_polylines
from .names import ALL_STAGES, CURVE_NAMES, KINDS, STAGES
from .parameters import _check_kinds, _preset_key, parameter_names, resolve_parameters
from .presets import PRESET_ORDER, preset_parameters
from .result import FeatureResult, KindResult, _as_arrays

if TYPE_CHECKING:
    import pymeshlab


MeshInput = Union[str, "os.PathLike[str]", "pymeshlab.MeshSet", "pymeshlab.Mesh", Sequence[np.ndarray]]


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
    if not (
        np.issubdtype(f_raw.dtype, np.integer)
        or (np.issubdtype(f_raw.dtype, np.floating) and np.all(f_raw == np.rint(f_raw)))
    ):
        raise ValueError(f"mesh: faces must hold integer vertex indices, got {f_raw.dtype}")
    f = f_raw.astype(np.int64)
    if f.min() < 0 or f.max() >= len(v):
        raise ValueError(f"mesh: faces refer to vertices outside 0..{len(v) - 1}")
    return v, f.astype(np.int32)


def load_mesh_file(ms: pymeshlab.MeshSet, path: str | os.PathLike[str], what: str) -> None:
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


def _load(mesh: MeshInput) -> tuple[pymeshlab.MeshSet, str, str | None]:
    """A private MeshSet holding a copy of ``mesh`` (compacted) as its only mesh, the mesh's
    name and the source file (None for a MeshSet or arrays)."""
    import pymeshlab

    ms = pymeshlab.MeshSet()
    source: str | None = None
    if isinstance(mesh, (str, os.PathLike)):
        path = Path(mesh)
        if not path.is_file():
            raise ValueError(
                f"mesh: file {path} does not exist" if not path.exists() else f"mesh: {path} is not a file"
            )
        load_mesh_file(ms, path, f"mesh: cannot read {path}")
        name, source = path.stem, str(path)
    elif isinstance(mesh, (pymeshlab.MeshSet, pymeshlab.Mesh)):
        if isinstance(mesh, pymeshlab.MeshSet) and mesh.mesh_number() == 0:
            raise ValueError("mesh: the MeshSet holds no mesh")
        m = mesh.current_mesh() if isinstance(mesh, pymeshlab.MeshSet) else mesh
        name = Path(m.label()).stem or "mesh"
        # A copy (the caller's mesh is left as it is). add_mesh leaves m's attributes bound to a
        # container that no longer exists (filters/plugin/stale_attributes.h): compact() only
        # moves their values, and the all-stages filter, the first to run on the copy, rebinds
        # them. (A copy from the arrays took 1.7 s against 0.6 s at 655K vertices.)
        ms.add_mesh(m, name)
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
        raise TypeError(
            "mesh must be a file path, a pymeshlab.MeshSet, a pymeshlab.Mesh, an object "
            "with vertices and faces (a trimesh.Trimesh) or a (vertices, faces) pair of "
            f"arrays, got {type(mesh).__name__}"
        )
    m = ms.current_mesh()
    m.compact()
    if m.vertex_number() == 0 or m.face_number() == 0:
        raise ValueError(f"mesh {name} has no triangles (the pipeline needs a triangle mesh)")
    return ms, name, source


def _one_line(e: BaseException) -> str:
    """An exception's message on one line (pymeshlab's span several lines)."""
    return " ".join(str(e).split()) or type(e).__name__


def recover_after_failure(ms: pymeshlab.MeshSet) -> None:
    """Apply a harmless filter (Select None) after one of MeshLab's own filters of ``ms`` failed.

    pymeshlab 2025.7 leaves its log pointing at a MeshSet whose filter raised; once that MeshSet
    is gone, the next mesh loaded anywhere in the process can crash (PyMeshLab issue #384). A
    filter that succeeds on the same MeshSet resets the pointer. The plugin's own filters reset
    it themselves when they fail (filters/plugin/pymeshlab_log.h) and need no call of this."""
    try:
        if ms.mesh_number() > 0:
            ms.set_selection_none()
    except Exception:  # nothing better to do: the caller reports the first failure
        pass


def _filter_error(e: Exception, given: Mapping[str, Any], name: str) -> ValueError:
    """A filter's refusal as a ``ValueError`` that names the argument at fault: a parameter
    (given by the caller, or any stage parameter the message starts with) if the message names
    it, else the mesh."""
    detail = _one_line(e)
    if "Details:" in detail:
        detail = detail.split("Details:", 1)[1].strip()
    # The filters' messages about a parameter start with its name ("alpha must be ...",
    # "max_iterations: the iteration cap ..."), after the filter's name that the plugin puts in
    # front of some: such a message is the parameter's.
    names = set(parameter_names())
    starts = [0] + [i + 2 for i in range(len(detail)) if detail.startswith(": ", i)]
    for start in starts:
        rest = detail[start:]
        first = rest.replace(",", " ").replace(":", " ").split()[:1]
        if first and first[0] in names:
            return ValueError(rest)  # it starts with the parameter's name already
    words = set(detail.replace("(", " ").replace(")", " ").replace(":", " ").split())
    for p in given:
        if p in words:
            return ValueError(f"{p}: {detail}")
    return ValueError(f"mesh {name}: {detail}")


def check_parameters(preset: str | None = None, **params: Any) -> dict[str, Any]:
    """Every stage parameter's value (:func:`resolve_parameters`), each also checked against the
    range the filters accept, before any mesh is read: the all-stages filter runs on a small
    sphere with them. Raises ``ValueError`` starting with the name of a parameter it refuses."""
    import pymeshlab

    from .plugin import load

    load()
    resolved = resolve_parameters(preset, **params)
    ms = pymeshlab.MeshSet()
    ms.create_sphere(subdiv=2)
    try:
        ms.apply_filter(ALL_STAGES, preset=len(PRESET_ORDER), **resolved)
    except pymeshlab.PyMeshLabException as e:
        error = _filter_error(e, params, "probe")
        if not str(error).startswith("mesh probe:"):  # the probe sphere itself is never at fault
            raise error from None
    return resolved


REFINE_CHOICES = ("auto", "off")  # extract's refine besides a percentage


def check_refine(refine: Any) -> float | str:
    """``refine`` of :func:`extract` checked: ``"auto"``, ``"off"`` or the longest edge to keep
    as a percentage of the bounding box diagonal, in (0, 100]; raises ``TypeError`` or
    ``ValueError`` starting with ``refine``."""
    if isinstance(refine, str):
        if refine in REFINE_CHOICES:
            return refine
        raise ValueError(
            f"refine: must be 'auto', 'off' or a percentage of the bounding box diagonal, got {refine!r}"
        )
    if isinstance(refine, bool) or not isinstance(refine, (int, float, np.integer, np.floating)):
        raise TypeError(
            f"refine: must be 'auto', 'off' or a number (a percentage), got {type(refine).__name__}"
        )
    if not (np.isfinite(refine) and 0 < refine <= 100):
        raise ValueError(
            f"refine: the percentage of the bounding box diagonal must be in (0, 100], got {refine}"
        )
    return float(refine)


def _refined_copy(
    vertices: np.ndarray, faces: np.ndarray, percent: float, name: str
) -> tuple[pymeshlab.MeshSet, str] | None:
    """A MeshSet holding the mesh with its edges longer than ``percent`` of its bounding box
    diagonal split (:func:`analysis.split_long_edges`), and the filter script of MeshLab's
    Subdivision Surfaces: Midpoint with that edge threshold, which splits alike in MeshLab; None
    where no edge is that long."""
    import pymeshlab

    limit = percent / 100 * float(np.linalg.norm(np.ptp(vertices, axis=0)))
    v, f = analysis.split_long_edges(vertices, faces, limit)
    if len(v) == len(vertices):
        return None
    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(v, f), name)
    # The script of the same split in MeshLab: the longest edge halves at least once a pass.
    longest = float(analysis.edge_lengths(vertices, faces).max())
    passes = int(np.clip(np.ceil(np.log2(max(longest / limit, 1.0))) + 1, 1, 64))
    probe = pymeshlab.MeshSet()
    probe.create_sphere(subdiv=0)
    probe.meshing_surface_subdivision_midpoint(iterations=passes, threshold=pymeshlab.PureValue(limit))
    return ms, _last_filter_block(probe)


def extract(
    mesh: MeshInput,
    kinds: str | Iterable[str] = KINDS,
    preset: str | None = None,
    refine: float | str = "auto",
    repair: bool = True,
    **params: Any,
) -> FeatureResult:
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
    refine: ``"auto"`` (the default): where stage 1 finds a coarse CAD tessellation (its returned
    ``coarse_tessellation``: faces that span from crease to crease, so that regions would cover
    whole faces and curves cross them), the stages run again on a copy whose edges longer than
    its ``refine_percent`` of the bounding box diagonal are split at their midpoints
    (:func:`analysis.split_long_edges`); a number: that percentage, on any mesh; ``"off"``:
    the mesh as given. ``script`` then starts with MeshLab's Subdivision Surfaces: Midpoint,
    which splits alike (but for the diagonal chosen where two are equally long).
    repair: True (the default): where the filters refuse the mesh for a defect that a MeshLab
    filter mends (duplicated vertices, zero-area faces, non-manifold edges, inconsistently
    oriented faces: :data:`REPAIRS`), the stages run on a copy that filter repaired, and where
    stage 1 finds patches that are not stitched together (its ``seam_vertices``: border vertices
    within ``seam_tolerance`` of another border vertex), on a copy whose close vertices MeshLab's
    Merge Close Vertices merged at that distance; False: such a mesh is refused, or runs as given,
    the message or the log naming the filter.

    Where the stages ran on a copy that differs from the mesh (repaired, refined), the per-vertex
    results are those of the copy's vertices at the mesh's own (which a refinement keeps first,
    and a repair keeps or merges), the polylines those of the copy; :attr:`FeatureResult.prepared`
    holds the result on the copy (which :meth:`FeatureResult.render` draws),
    :attr:`FeatureResult.preparation` the steps, and ``script`` starts with them.

    The four stages run for the kinds through the all-stages filter
    (``compute_feature_regions_and_curves``, which gives exactly what the four stage filters give
    one after the other, computes stage 1 once for both kinds and runs the second kind in a
    second thread). A kind without any feature (all its weights equal, e.g. no concave edge on a
    convex solid) skips stages 2-4, and one whose stage 2 finds no region skips stages 3-4: its
    regions are all -1 and it has no boundary and no curve.

    Raises ``ValueError`` naming the argument at fault: ``mesh`` (missing or unreadable file,
    no triangles, or a mesh the filters refuse even repaired, or with ``repair=False``, with the
    MeshLab filter that repairs it), ``kinds``, ``preset``, ``refine``, ``repair`` or the
    parameter (unknown name, bad value).
    """
    from .plugin import load

    load()
    kinds_ = _check_kinds(kinds)
    refine_ = check_refine(refine)
    if not isinstance(repair, (bool, np.bool_)):
        raise TypeError(f"repair: must be True or False, got {type(repair).__name__}")
    resolved = resolve_parameters(preset, **params)
    given = dict(params)
    if _preset_key(preset) is not None:
        given.update(preset_parameters(preset))  # type: ignore[arg-type]
    ms, name, source = _load(mesh)
    run = _Extraction(ms, name, kinds_, resolved, given, repair)
    if isinstance(refine_, float):
        run.refine(refine_)
    out = run.stages()
    first = _first_weights(out, kinds_)
    if repair and first.get("seam_vertices") and run.stitch(float(first["seam_tolerance"])):
        out = run.stages()
        first = _first_weights(out, kinds_)
    if (
        refine_ == "auto"
        and first.get("coarse_tessellation")
        and run.refine(float(first["refine_percent"]), "a coarse CAD tessellation: ")
    ):
        out = run.stages()
    return run.result(out, _preset_key(preset), source, bool(resolved.get("cut_mesh")))


#: The repairs extract makes on its copy of a mesh that the filters refuse, by the pymeshlab
#: filter their message names (each refusal names the MeshLab filter that repairs it).
REPAIRS = (
    "meshing_remove_duplicate_vertices",
    "meshing_remove_null_faces",
    "meshing_repair_non_manifold_edges",
    "meshing_re_orient_faces_coherently",
)


class _Extraction:
    """One :func:`extract`: the private MeshSet whose current mesh the stages run on, and the
    steps that made that copy differ from the mesh as given (repairs the filters asked for, a
    split of the long edges), each a named method; :meth:`result` maps the results back to the
    mesh as given."""

    def __init__(
        self,
        ms: pymeshlab.MeshSet,
        name: str,
        kinds: tuple[str, ...],
        resolved: dict[str, Any],
        given: dict[str, Any],
        repair: bool,
    ) -> None:
        self.ms, self.name, self.kinds, self.resolved, self.given, self.repair = (
            ms,
            name,
            kinds,
            resolved,
            given,
            repair,
        )
        self.given_mesh: tuple[np.ndarray, np.ndarray] | None = None  # once the copy differs from it
        self.steps: list[str] = []  # what was done to the copy, in order
        self.blocks: list[str] = []  # those steps as filter-script blocks, in order
        self.repaired = False  # a repair may have merged or moved vertices: map them by position
        self.merge_tolerance = 0.0  # how far a merge may have moved a vertex (stitch)
        self.source_id = self.layers_before = 0

    def keep_given(self) -> None:
        """The mesh as given, before the first step changes the copy."""
        if self.given_mesh is None:
            m = self.ms.current_mesh()
            self.given_mesh = (
                np.array(m.vertex_matrix(), dtype=float),
                np.array(m.face_matrix(), dtype=np.int64),
            )

    def stages(self) -> dict[str, Any]:
        """The all-stages filter on the copy, repaired first where it refuses the copy for a
        defect one of the REPAIRS mends (each applied once): its returned values."""
        import pymeshlab

        feature_kinds = 0 if len(self.kinds) == 2 else (1 if self.kinds == ("convex",) else 2)
        while True:
            self.source_id, self.layers_before = self.ms.current_mesh_id(), self.ms.mesh_number()
            try:  # preset Custom: every value given, as resolved here
                out = self.ms.apply_filter(
                    ALL_STAGES, preset=len(PRESET_ORDER), feature_kinds=feature_kinds, **self.resolved
                )
                self.ms.set_current_mesh(self.source_id)
                return dict(out or {})
            except pymeshlab.PyMeshLabException as e:
                fix = re.search(r"pymeshlab: (meshing_\w+)\)", _one_line(e))
                if not (self.repair and fix and fix[1] in REPAIRS and fix[1] not in self.steps):
                    raise _filter_error(e, self.given, self.name) from None
                if not self.mend(fix[1]):
                    raise _filter_error(e, self.given, self.name) from None

    def mend(self, repair: str) -> bool:
        """Apply the pymeshlab filter ``repair`` to the copy; False where it fails."""
        import pymeshlab

        self.keep_given()
        self.ms.set_current_mesh(self.source_id)
        try:
            self.ms.apply_filter(repair)
        except pymeshlab.PyMeshLabException:
            recover_after_failure(self.ms)
            return False
        self.ms.current_mesh().compact()
        self.steps.append(repair)
        self.blocks.append(_last_filter_block(self.ms))
        self.repaired = True
        return True

    def stitch(self, tolerance: float) -> bool:
        """The copy with its vertices closer than ``tolerance`` merged (MeshLab's Merge Close
        Vertices), so that patches whose outlines carry separate copies of their vertices are one
        surface; False, the copy as it was, where the filter fails or merges nothing."""
        import pymeshlab

        self.keep_given()
        # In a MeshSet of its own: the stages' layers of the run before go with the old one
        # (MeshLab would label the next run's "... (1)"). From the arrays, as refine does: with
        # add_mesh, the copy's attributes would be bound to a dead container
        # (filters/plugin/stale_attributes.h), and MeshLab's merge runs on it before any of ours.
        m = self.ms.mesh(self.source_id)
        ms = pymeshlab.MeshSet()
        ms.add_mesh(pymeshlab.Mesh(m.vertex_matrix(), m.face_matrix()), self.name)
        before = ms.current_mesh().vertex_number()
        try:
            ms.meshing_merge_close_vertices(threshold=pymeshlab.PureValue(tolerance))
        except pymeshlab.PyMeshLabException:
            recover_after_failure(ms)
            return False
        ms.current_mesh().compact()
        if ms.current_mesh().vertex_number() == before:
            return False
        self.ms, self.source_id = ms, ms.current_mesh_id()
        self.steps.append(f"meshing_merge_close_vertices (patches not stitched together: {tolerance:.3g})")
        self.blocks.append(_last_filter_block(self.ms))
        self.repaired = True
        self.merge_tolerance = tolerance
        return True

    def refine(self, percent: float, why: str = "") -> bool:
        """The copy with its edges longer than ``percent`` of the diagonal split, in a MeshSet of
        its own; ``why`` goes into the step's description. False, the copy as it was, where no
        edge is that long."""
        m = self.ms.current_mesh()
        v, f = np.array(m.vertex_matrix(), dtype=float), np.array(m.face_matrix(), dtype=np.int64)
        refined = _refined_copy(v, f, percent, self.name)
        if refined is None:
            return False
        self.keep_given()
        self.ms, block = refined
        split = f"edges longer than {percent:g}% of the diagonal split"
        self.steps.append(f"meshing_surface_subdivision_midpoint ({why}{split})")
        self.blocks.append(block)
        return True

    def result(self, out: dict[str, Any], preset: str | None, source: str | None, cut: bool) -> FeatureResult:
        """The results of the last :meth:`stages`, on the mesh as given."""
        m = self.ms.mesh(self.source_id)
        # The result's copies of the mesh are made after the filter, so that they do not add to
        # its peak memory.
        result = FeatureResult(
            self.name,
            np.array(m.vertex_matrix(), dtype=float),
            np.array(m.face_matrix(), dtype=np.int64),
            self.kinds,
            self.resolved,
            preset,
            source,
        )
        _read_all_stages(self.ms, self.source_id, self.layers_before, out, result, cut)
        if self.given_mesh is not None:
            result = _on_given_mesh(result, *self.given_mesh, self.steps, self.repaired, self.merge_tolerance)
        with tempfile.TemporaryDirectory() as tmp:
            script = Path(tmp) / "chain.mlx"
            self.ms.save_filter_script(str(script))
            text = script.read_text(encoding="utf-8")
        # The steps first, as MeshLab runs them, then the all-stages filter (the last block: a
        # refined copy's MeshSet holds it alone, a repaired one the repairs and Select None too).
        at = text.index("<filter ")
        result.script = text[:at] + "".join(b + "\n " for b in self.blocks) + text[text.rindex("<filter ") :]
        return result


def _last_filter_block(ms: pymeshlab.MeshSet) -> str:
    """The filter-script block of the last filter applied to ``ms``."""
    with tempfile.TemporaryDirectory() as tmp:
        script = Path(tmp) / "steps.mlx"
        ms.save_filter_script(str(script))
        last = ElementTree.parse(script).getroot().findall("filter")[-1]
    last.tail = None  # a parameterless filter is one empty element: no closing tag to search for
    return ElementTree.tostring(last, encoding="unicode")


def _vertex_map(given: np.ndarray, copy: np.ndarray, tolerance: float = 0.0) -> np.ndarray:
    """For each vertex of ``given``, the index of a vertex of ``copy`` at exactly its position
    (the first such), else (``tolerance`` above 0) the nearest one within ``tolerance``, else -1.
    Both point sets sorted together by (x, y, z) with the given points before the copy's at equal
    positions (np.lexsort, stable): the copy's point at or after a given point in that order is
    the only candidate. (Sorting the points as records took 11 s at 1M vertices, against about
    1 s.) Where the copy starts with the given vertices unchanged (a repair that removes only
    faces, a refinement), vertex i is vertex i."""
    copy = np.asarray(copy, dtype=float).reshape(-1, 3)
    given = np.asarray(given, dtype=float).reshape(-1, 3)
    if len(copy) == 0:
        return np.full(len(given), -1, dtype=np.int64)
    if len(copy) >= len(given) and np.array_equal(copy[: len(given)], given):
        return np.arange(len(given), dtype=np.int64)
    points = np.vstack([given, copy])
    is_copy = np.r_[np.zeros(len(given), dtype=bool), np.ones(len(copy), dtype=bool)]
    order = np.lexsort((is_copy, points[:, 2], points[:, 1], points[:, 0]))
    # per sorted position: the sorted position of the first copy point at or after it
    position = np.where(is_copy[order], np.arange(len(order)), len(order))
    next_copy = np.minimum.accumulate(position[::-1])[::-1]
    at = np.empty(len(given), dtype=np.int64)
    mine = ~is_copy[order]
    at[order[mine]] = next_copy[mine]
    found = at < len(order)
    candidate = np.where(found, order[np.minimum(at, len(order) - 1)] - len(given), 0)
    found &= np.all(copy[candidate] == given, axis=1)
    out = np.where(found, candidate, -1)
    if tolerance > 0 and not found.all():
        from scipy.spatial import cKDTree

        lost = np.flatnonzero(~found)
        distance, nearest = cKDTree(copy).query(given[lost], distance_upper_bound=tolerance)
        near = np.isfinite(distance)
        out[lost[near]] = nearest[near]
    return out


def _on_given_mesh(
    prepared: FeatureResult,
    vertices: np.ndarray,
    faces: np.ndarray,
    steps: list[str],
    repaired: bool,
    tolerance: float = 0.0,
) -> FeatureResult:
    """The result on the mesh as given (``vertices``, ``faces``) of a run on the copy that
    ``steps`` prepared: the per-vertex values of the copy's vertices at the mesh's own (the
    first ones of a refinement; by position after a repair, within ``tolerance`` where a merge
    moved them, -1 and 0 where none is), the polylines, values and timings of the run, and
    ``prepared`` itself."""
    n = len(vertices)
    if repaired:
        source = _vertex_map(vertices, prepared.vertices, tolerance)
    else:
        if not np.array_equal(prepared.vertices[:n], vertices):
            raise RuntimeError("refine: the midpoint subdivision moved the mesh's own vertices")
        source = np.arange(n)
    missing = source < 0
    result = dataclasses.replace(
        prepared, vertices=vertices, faces=faces, by_kind={}, prepared=prepared, preparation=list(steps)
    )

    def at(values: np.ndarray, none: float) -> np.ndarray:
        out = values[np.maximum(source, 0)]
        out[missing] = none
        return out

    for kind, r in prepared.by_kind.items():
        result.by_kind[kind] = dataclasses.replace(
            r,
            weights=at(r.weights, 0.0),
            raw_regions=at(r.raw_regions, -1),
            regions=at(r.regions, -1),
            curve_ids=at(r.curve_ids, -1),
        )
    return result


def _first_weights(out: dict[str, Any], kinds: Sequence[str]) -> dict[str, Any]:
    """Stage 1's values as the all-stages filter returned them for the first kind."""
    return {k.split(".", 2)[2]: v for k, v in out.items() if k.startswith(f"{kinds[0]}.weights.")}


def _read_all_stages(
    ms: pymeshlab.MeshSet,
    source_id: int,
    layers_before: int,
    out: dict[str, Any],
    result: FeatureResult,
    cut: bool,
) -> None:
    """Fill ``result`` from what the all-stages filter wrote: the per-kind attributes of the
    source mesh, the layers it added (told apart by their labels) and its returned values."""
    layers = {ms.mesh(i).label(): ms.mesh(i) for i in range(layers_before, ms.mesh_number())}

    def layer(what: str) -> pymeshlab.Mesh | None:
        return next((mesh for label, mesh in layers.items() if label.endswith(" " + what)), None)

    result.timings = {key: float(out.get(f"seconds_{key}", 0.0)) for key, _ in STAGES}
    for kind in result.kinds:
        result.by_kind[kind] = _read_kind(ms.mesh(source_id), kind, out, layer)
        if cut:
            result.by_kind[kind].cut_mesh = _cut_mesh(
                layer(f"{kind} regions (cut)"), result.by_kind[kind], result
            )


def _stage_values(out: dict[str, Any], kind: str) -> dict[str, dict[str, Any] | None]:
    """The values the all-stages filter returned for ``kind`` (``<kind>.<stage>.<value>``), by
    stage; None for a stage that did not run."""
    stats: dict[str, dict[str, Any] | None] = {}
    for key, _ in STAGES:
        values = {k.split(".", 2)[2]: v for k, v in out.items() if k.startswith(f"{kind}.{key}.")}
        stats[key] = values or None
    return stats


def _read_kind(
    m: pymeshlab.Mesh,
    kind: str,
    out: dict[str, Any],
    layer: Callable[[str], pymeshlab.Mesh | None],
) -> KindResult:
    """One kind of :func:`_read_all_stages`: its attributes of the source mesh ``m``, its
    boundary and curve layers (``layer(what)`` finds one by its label) and returned values."""
    stats = _stage_values(out, kind)
    ran = stats["raw_regions"] is not None
    none = np.full(m.vertex_number(), -1, dtype=np.int64)
    boundaries = boundary_polylines(layer(f"{kind} boundaries")) if stats["smooth_regions"] else []
    curves = _as_arrays(boundary_polylines(layer(CURVE_NAMES[kind]))) if stats["curves"] else []
    return KindResult(
        kind,
        weights=np.array(m.vertex_custom_scalar_attribute_array(f"featreg_{kind}_weight"), dtype=float),
        raw_regions=_int_attribute(m, f"featreg_{kind}_raw_region") if ran else none,
        regions=_int_attribute(m, f"featreg_{kind}_region") if ran else none.copy(),
        curve_ids=_int_attribute(m, f"featreg_{kind}_curve") if ran else none.copy(),
        boundaries=_as_arrays(boundaries),
        boundary_regions=[b.region for b in boundaries],
        curves=curves,
        stats=stats,
        timings={key: float(out.get(f"{kind}.seconds.{key}", 0.0)) for key, _ in STAGES},
    )


def _cut_mesh(cut_layer: pymeshlab.Mesh | None, kind: KindResult, result: FeatureResult) -> CutMesh:
    """A kind's cut mesh: its ``regions (cut)`` layer, or the mesh itself, every face outside,
    for a kind without smooth regions."""
    if cut_layer is not None and kind.stats["smooth_regions"]:
        return CutMesh.from_layer(cut_layer)
    return CutMesh.uncut(result.vertices, result.faces)
