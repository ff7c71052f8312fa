"""The result of :func:`meshlab_featreg.extract` on one mesh (:class:`FeatureResult`): its arrays
per kind (a :class:`KindResult` each), counts and summary, the files it saves and reads back
(:func:`read_result`), and its pictures."""

from __future__ import annotations

import json
import numbers
import os
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

import numpy as np

from . import palette
from .layers import Boundary, CutMesh
from .names import CURVE_NAMES, KINDS

if TYPE_CHECKING:
    from PIL import Image

    from .render import Overlay, View


#: Colours of :meth:`FeatureResult.render` (:mod:`meshlab_featreg.palette`): the regions as the
#: paper's Fig. 8 (red convex, blue concave, purple both), the curves dark over them.
SURFACE = palette.SURFACE
REGION_COLORS = palette.REGION
BOTH_COLOR = palette.BOTH
CURVE_COLORS = palette.DARK
BOUNDARY_COLORS = palette.BOUNDARY_PICTURE


def _distinct(ids: np.ndarray) -> int:
    """How many ids >= 0 occur."""
    return int(np.unique(ids[ids >= 0]).size)


def _closed(points: np.ndarray) -> bool:
    """Whether a point array is a closed loop as :func:`_as_arrays` writes one."""
    return len(points) > 2 and bool(np.array_equal(points[0], points[-1]))


def _as_arrays(polylines: list[Boundary]) -> list[np.ndarray]:
    """Point arrays, a closed loop with its first point repeated at its end."""
    return [np.vstack([b.points, b.points[:1]]) if b.closed else b.points for b in polylines]


def _as_boundaries(polylines: list[np.ndarray], ids: Sequence[int]) -> list[Boundary]:
    """The inverse of :func:`_as_arrays`: a :class:`Boundary` per point array (a closed loop
    without its repeated last point) with its id."""
    return [Boundary(p[:-1] if _closed(p) else p, _closed(p), int(i)) for p, i in zip(polylines, ids)]


@dataclass(repr=False)
class KindResult:
    """The results of :func:`extract` for one kind of feature (``kind``: ``"convex"`` or
    ``"concave"``) on the mesh of its :class:`FeatureResult`.

    ``weights`` (n,) float, stage 1; ``raw_regions`` (n,) int, stage 2 region id or -1;
    ``regions`` (n,) int, stage 3 smooth region id or -1; ``curve_ids`` (n,) int, the curve id
    of stage 4's skeleton vertices or -1; ``boundaries`` list of (k, 3) arrays, the smooth
    regions' boundary polylines in the order of stage 3's layer (a closed loop ends with its
    first point repeated, an open chain ends on the mesh border), with ``boundary_regions`` the
    region id of each; ``curves`` list of (k, 3) arrays, stage 4's ridges (convex) or ravines
    (concave), likewise; ``stats`` the values each stage filter returned, by stage (``weights``,
    ``raw_regions``, ``smooth_regions``, ``curves``; None for a stage that did not run: no
    feature of the kind at all, or no region); ``timings`` seconds per stage for this kind
    (stage 1's time shared between the kinds split between them); ``cut_mesh`` (only with
    ``cut_mesh=True``, else None) the mesh cut along the smooth boundaries (:class:`CutMesh`).
    """

    kind: str
    weights: np.ndarray
    raw_regions: np.ndarray
    regions: np.ndarray
    curve_ids: np.ndarray
    boundaries: list[np.ndarray] = field(default_factory=list)
    boundary_regions: list[int] = field(default_factory=list)
    curves: list[np.ndarray] = field(default_factory=list)
    stats: dict[str, dict[str, Any] | None] = field(default_factory=dict)
    timings: dict[str, float] = field(default_factory=dict)
    cut_mesh: CutMesh | None = None

    def __repr__(self) -> str:
        """One line: the kind, its regions and curves."""
        return (
            f"<KindResult {self.kind}: {_distinct(self.regions)} regions, {len(self.curves)} "
            f"{CURVE_NAMES[self.kind]}>"
        )

    def counts(self) -> dict[str, int | float]:
        """Raw and smooth regions, vertices in them, boundary polylines, curves, junctions and
        the curves' total length (mesh units)."""
        curves = self.stats.get("curves") or {}
        return {
            "raw_regions": _distinct(self.raw_regions),
            "raw_region_vertices": int(np.count_nonzero(self.raw_regions >= 0)),
            "regions": _distinct(self.regions),
            "region_vertices": int(np.count_nonzero(self.regions >= 0)),
            "boundaries": len(self.boundaries),
            "curves": len(self.curves),
            "junctions": int(curves.get("junctions", 0)),
            "curve_length": float(curves.get("total_length", 0.0)),
        }

    def boundary_polylines(self) -> list[Boundary]:
        """The boundaries as :class:`Boundary` objects: points without the repeated first point
        of a loop, whether it is closed, and the region id."""
        return _as_boundaries(self.boundaries, self.boundary_regions)

    def curve_polylines(self) -> list[Boundary]:
        """The curves as :class:`Boundary` objects, like :meth:`boundary_polylines`; the id is
        the curve's index (as in :attr:`curve_ids`)."""
        return _as_boundaries(self.curves, range(len(self.curves)))


@dataclass
class FeatureResult:
    """The result of :func:`extract` on one mesh.

    ``by_kind`` holds a :class:`KindResult` per kind extracted (``kinds``: ``"convex"`` and/or
    ``"concave"``, in the order they ran): its weights, raw and smooth regions, boundaries,
    curves, stage values, timings and cut mesh. ``vertices`` (n, 3) and ``faces`` (m, 3) are
    the mesh the arrays index (the input, compacted); ``params`` every stage parameter's value;
    ``timings`` seconds per stage (``weights``, ``raw_regions``, ``smooth_regions``, ``curves``:
    the filter's run time summed over the kinds); ``script`` the chain run, as a MeshLab filter
    script (.mlx text); ``prepared`` the same results on the copy the stages ran on where
    extract repaired it or split its long edges (``repair``, ``refine``), None where they ran on
    the mesh itself, and ``preparation`` those steps (pymeshlab filter names), in order.

    The per-kind values are also read as dictionaries keyed by kind, built from ``by_kind`` on
    each access (read-only mappings: an assignment into one raises TypeError; change ``by_kind``
    instead): ``weights``, ``raw_regions``,
    ``regions``, ``boundaries``, ``boundary_regions``, ``curves``, ``curve_ids``, ``stats``,
    ``kind_timings`` (each kind's :attr:`KindResult.timings`) and ``cut_meshes`` (the kinds
    with a cut mesh), so that ``result.regions["convex"]`` is
    ``result.by_kind["convex"].regions``.
    """

    name: str
    vertices: np.ndarray
    faces: np.ndarray
    kinds: tuple[str, ...]
    params: dict[str, int | float]
    preset: str | None = None
    source: str | None = None
    by_kind: dict[str, KindResult] = field(default_factory=dict)
    timings: dict[str, float] = field(default_factory=dict)
    script: str = ""
    prepared: FeatureResult | None = None
    preparation: list[str] = field(default_factory=list)

    # ------------------------------------------------------------------- per-kind dictionaries

    def _per_kind(self, attribute: str) -> Mapping[str, Any]:
        """``attribute`` of each :class:`KindResult`, by kind, as a read-only mapping: an
        assignment into it raises TypeError instead of being lost."""
        return MappingProxyType({kind: getattr(r, attribute) for kind, r in self.by_kind.items()})

    @property
    def weights(self) -> Mapping[str, np.ndarray]:
        """Stage 1's weights per kind, (n,) float."""
        return self._per_kind("weights")

    @property
    def raw_regions(self) -> Mapping[str, np.ndarray]:
        """Stage 2's region id per kind, (n,) int, -1 for none."""
        return self._per_kind("raw_regions")

    @property
    def regions(self) -> Mapping[str, np.ndarray]:
        """Stage 3's smooth region id per kind, (n,) int, -1 for none."""
        return self._per_kind("regions")

    @property
    def boundaries(self) -> Mapping[str, list[np.ndarray]]:
        """The smooth regions' boundary polylines per kind, (k, 3) arrays."""
        return self._per_kind("boundaries")

    @property
    def boundary_regions(self) -> Mapping[str, list[int]]:
        """The region id of each boundary polyline, per kind."""
        return self._per_kind("boundary_regions")

    @property
    def curves(self) -> Mapping[str, list[np.ndarray]]:
        """Stage 4's ridges (convex) or ravines (concave) per kind, (k, 3) arrays."""
        return self._per_kind("curves")

    @property
    def curve_ids(self) -> Mapping[str, np.ndarray]:
        """The curve id of stage 4's skeleton vertices per kind, (n,) int, -1 elsewhere."""
        return self._per_kind("curve_ids")

    @property
    def stats(self) -> Mapping[str, dict[str, dict[str, Any] | None]]:
        """What each stage filter returned, per kind and stage (None: the stage did not run)."""
        return self._per_kind("stats")

    @property
    def turned(self) -> bool:
        """True where stage 1 read the faces turned: they point into the volume they enclose, so
        (with ``orientation`` 0, the default) convex and concave are those of the outside."""
        return self._stage1_says("turned")

    @property
    def coarse_tessellation(self) -> bool:
        """True where stage 1 judged the mesh the stages ran on a coarse CAD tessellation (faces
        that span from crease to crease; extract's ``refine`` splits them)."""
        return self._stage1_says("coarse_tessellation")

    @property
    def spikes(self) -> int:
        """How many vertices stage 1 took for spikes (a scan's outliers) and measured, as stages
        2-4 read them, on the surface of their neighbours (``ignore_spikes``)."""
        return self._stage1_count("spike_vertices")

    @property
    def small_components(self) -> tuple[int, int]:
        """The connected components that stage 1 left out of the weights' unit (each under 1% of
        the vertices, as a scan's floating debris), and their vertices."""
        return self._stage1_count("small_components"), self._stage1_count("unit_left_out_vertices")

    def _stage1_count(self, value: str) -> int:
        """The largest count ``value`` that stage 1 returned for any kind (0 where none did)."""
        return max((int((s.get("weights") or {}).get(value, 0)) for s in self.stats.values()), default=0)

    def _stage1_says(self, value: str) -> bool:
        """Whether stage 1 returned ``value`` true for any kind."""
        return any(bool((s.get("weights") or {}).get(value, False)) for s in self.stats.values())

    @property
    def kind_timings(self) -> Mapping[str, dict[str, float]]:
        """Seconds per stage, per kind."""
        return self._per_kind("timings")

    @property
    def cut_meshes(self) -> Mapping[str, CutMesh]:
        """The mesh cut along the smooth boundaries, per kind (``cut_mesh=True`` only)."""
        return MappingProxyType({k: r.cut_mesh for k, r in self.by_kind.items() if r.cut_mesh is not None})

    # --------------------------------------------------------------------------- summaries

    def __repr__(self) -> str:
        """One line: the mesh, its size and per kind the regions and curves."""
        kinds = ", ".join(
            f"{kind}: {int(r.regions.max()) + 1 if r is not None else 0} "
            f"regions, {len(r.curves) if r is not None else 0} {CURVE_NAMES[kind]}"
            for kind, r in ((kind, self.by_kind.get(kind)) for kind in self.kinds)
        )
        size = f"{len(self.vertices)} vertices, {len(self.faces)} faces"
        if self.prepared is not None:
            size += f" (run on a prepared copy of {len(self.prepared.vertices)} vertices)"
        return f"<FeatureResult {self.name!r}: {size}; {kinds}>"

    def counts(self) -> dict[str, dict[str, int | float]]:
        """Per kind: :meth:`KindResult.counts` (raw and smooth regions, vertices in them,
        boundary polylines, curves, junctions and the curves' total length)."""
        return {kind: self.by_kind[kind].counts() for kind in self.kinds}

    def summary(self) -> dict[str, Any]:
        """What :meth:`save` writes as JSON: mesh, kinds, preset, parameters, counts, timings
        and every stage filter's returned values."""
        return {
            "mesh": self.name,
            "source": self.source,
            "vertices": int(len(self.vertices)),
            "faces": int(len(self.faces)),
            "preparation": list(self.preparation),
            "prepared_vertices": None if self.prepared is None else int(len(self.prepared.vertices)),
            "kinds": list(self.kinds),
            "preset": self.preset,
            "params": _plain(self.params),
            "counts": self.counts(),
            "timings": _plain(self.timings),
            "kind_timings": _plain(self.kind_timings),
            "stats": _plain(self.stats),
        }

    # ------------------------------------------------------------------------------ files

    def vertex_properties(self) -> dict[str, np.ndarray]:
        """The per-vertex results as :meth:`save` writes them into the PLY file: ``quality``
        (the first kind's weight, which MeshLab shows as vertex quality), then per kind
        ``<kind>_weight``, ``<kind>_raw_region``, ``<kind>_smooth_region`` and ``<kind>_curve``
        (region and curve ids, -1 for none, as int32: the PLY gets int properties for them)."""
        ks = [self.by_kind[kind] for kind in self.kinds]
        props = {"quality": ks[0].weights}
        props.update({f"{r.kind}_weight": r.weights for r in ks})
        props.update({f"{r.kind}_raw_region": r.raw_regions.astype(np.int32) for r in ks})
        props.update({f"{r.kind}_smooth_region": r.regions.astype(np.int32) for r in ks})
        props.update({f"{r.kind}_curve": r.curve_ids.astype(np.int32) for r in ks})
        return props

    def save(
        self, path_prefix: str | os.PathLike[str], summary: bool = True, polylines: str = "obj"
    ) -> list[Path]:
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
        for suffix, lines in self._polyline_files(polylines):
            paths.append(named(suffix))
            writers[polylines](
                paths[-1], [b.points for b in lines], [b.closed for b in lines], [b.region for b in lines]
            )
        for kind, cut in self.cut_meshes.items():
            paths.append(named(f"_{kind}_regions_cut.ply"))
            _write_cut_mesh(paths[-1], kind, cut)
        if summary:
            paths.append(named("_summary.json"))
            write_text_atomic(paths[-1], json.dumps(self.summary(), indent=2) + "\n")
        return paths

    def _polyline_files(self, polylines: str) -> list[tuple[str, list[Boundary]]]:
        """The polyline files of :meth:`save` in the order it writes them: each kind's
        boundaries, then each kind's curves, as ``(file name suffix, polylines)``."""
        ks = [self.by_kind[kind] for kind in self.kinds]
        files = [(f"_{r.kind}_boundaries.{polylines}", r.boundary_polylines()) for r in ks]
        return files + [(f"_{CURVE_NAMES[r.kind]}.{polylines}", r.curve_polylines()) for r in ks]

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
        none = np.zeros(len(self.vertices), dtype=bool)
        inside = {k: self.by_kind[k].regions >= 0 if k in self.by_kind else none for k in KINDS}
        return palette.region_colors(inside["convex"], inside["concave"])

    def image(
        self,
        view: View = None,
        size: int | tuple[int, int] = 900,
        boundaries: bool = False,
        shading: str = "smooth",
        line_width: float | None = None,
        caption: bool | str = False,
    ) -> Image.Image:
        """The picture :meth:`render` writes, as a ``PIL.Image``: of :attr:`prepared` where the
        stages ran on a prepared copy (the same surface, its regions to the copy's vertices)."""
        from .render import render_image

        if self.prepared is not None:
            return self.prepared.image(view, size, boundaries, shading, line_width, caption)

        width, height = _size(size)
        lines, colors = self._drawn_polylines(boundaries)
        if line_width is None:
            line_width = max(1.5, 2.4 * min(width, height) / 700.0)
        overlays = self._overlays()
        surface = (
            np.tile(np.array(SURFACE, dtype=np.uint8), (len(self.vertices), 1))
            if overlays
            else self.vertex_colors()
        )
        try:
            picture = render_image(
                self.vertices,
                self.faces,
                surface,
                overlays=overlays,
                polylines=lines,
                polyline_colors=colors,
                view=self._feature_view() if view is None else view,
                size=(width, height),
                shading=shading,
                fit="tight",
                line_width=line_width,
            )
        except (TypeError, ValueError) as e:
            if "shading" in str(e):
                raise ValueError(str(e)) from None
            raise ValueError(f"view: {e}") from None
        if not caption:
            return picture
        return _captioned(picture, caption if isinstance(caption, str) else self.caption())

    def _drawn_polylines(self, boundaries: bool) -> tuple[list[np.ndarray], list[tuple[int, int, int]]]:
        """The polylines of :meth:`image` and their colours: each kind's boundaries (if asked),
        then each kind's curves."""
        ks = [self.by_kind[kind] for kind in self.kinds]
        pairs = [(r.boundaries, BOUNDARY_COLORS[r.kind]) for r in ks] if boundaries else []
        pairs += [(r.curves, CURVE_COLORS[r.kind]) for r in ks]
        return [p for lines, _ in pairs for p in lines], [c for lines, c in pairs for _ in lines]

    def _feature_view(self) -> dict[str, object]:
        """The automatic view of :meth:`image`: the side that shows the features (the faces
        touching a region or a curve), :func:`meshlab_featreg.render.auto_view`."""
        from .render import auto_view

        marked = np.zeros(len(self.vertices), dtype=bool)
        for kind in self.kinds:
            r = self.by_kind[kind]
            marked |= (r.regions >= 0) | (r.curve_ids >= 0)
        return auto_view(self.vertices, self.faces, feature_faces=marked[self.faces].any(axis=1))

    def _overlays(self) -> list[Overlay]:
        """With the cut meshes, the regions with their exact smooth borders (the second kind's
        overlap with the first in :data:`BOTH_COLOR`); none without them (the picture then
        colours the vertices)."""
        from .render import Overlay

        return [
            Overlay(
                cut.vertices, cut.faces[cut.face_region >= 0], REGION_COLORS[kind], BOTH_COLOR if i else None
            )
            for i, (kind, cut) in enumerate(self.cut_meshes.items())
        ]

    def caption(self) -> str:
        """Two lines: the mesh and the region and curve counts per kind."""
        c = self.counts()
        parts = [
            f"{_counted(c[k]['regions'], f'{k} regions')}, {_counted(c[k]['curves'], CURVE_NAMES[k])}"
            for k in self.kinds
        ]
        return f"{self.name}: {len(self.vertices)} vertices\n" + "; ".join(parts)

    def render(
        self,
        path: str | os.PathLike[str],
        view: View = None,
        size: int | tuple[int, int] = 900,
        boundaries: bool = False,
        shading: str = "smooth",
        line_width: float | None = None,
        caption: bool | str = False,
    ) -> Path:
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
        img = self.image(
            view=view,
            size=size,
            boundaries=boundaries,
            shading=shading,
            line_width=line_width,
            caption=caption,
        )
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
    from .io import read_ply

    prefix = Path(path_prefix)
    summary = json.loads(_saved_file(prefix, "_summary.json").read_text(encoding="utf-8"))
    vertices, faces, props = read_ply(_saved_file(prefix, "_features.ply"))
    result = FeatureResult(
        summary["mesh"],
        vertices,
        faces,
        tuple(summary["kinds"]),
        summary["params"],
        summary["preset"],
        summary["source"],
        timings=summary["timings"],
    )
    for kind in result.kinds:
        result.by_kind[kind] = _read_kind(prefix, kind, props, summary)
    return result


def _saved_file(prefix: Path, suffix: str) -> Path:
    """The file ``<prefix><suffix>``; ValueError if it is missing."""
    path = prefix.with_name(prefix.name + suffix)
    if not path.is_file():
        raise ValueError(f"path_prefix: {path} is missing (FeatureResult.save writes it)")
    return path


def _read_polylines(prefix: Path, stem: str) -> tuple[list[np.ndarray], list[int]]:
    """The polylines of ``<prefix><stem>.ply`` (``save(polylines="ply")``) or else ``.obj``, as
    :class:`KindResult` holds them (a loop's first point repeated), and their ids."""
    from .io import read_obj_polylines, read_ply_polylines

    ply = prefix.with_name(prefix.name + stem + ".ply")
    read = (
        read_ply_polylines(ply) if ply.is_file() else read_obj_polylines(_saved_file(prefix, stem + ".obj"))
    )
    return [np.vstack([p, p[:1]]) if closed else p for p, closed, _ in read], [tag for _, _, tag in read]


def _read_kind(prefix: Path, kind: str, props: dict[str, np.ndarray], summary: dict[str, Any]) -> KindResult:
    """One kind of :func:`read_result`: its per-vertex results from the PLY properties
    ``props``, its polyline files and cut mesh, its stage values and timings from ``summary``."""
    from .io import read_ply_elements

    boundaries, boundary_regions = _read_polylines(prefix, f"_{kind}_boundaries")
    curves, _ = _read_polylines(prefix, f"_{CURVE_NAMES[kind]}")
    cut = None
    if summary["params"].get("cut_mesh"):
        cut_v, cut_f, _, face_props = read_ply_elements(_saved_file(prefix, f"_{kind}_regions_cut.ply"))
        cut = CutMesh(cut_v, cut_f, face_props["smooth_region"].astype(np.int64))
    return KindResult(
        kind,
        weights=props[f"{kind}_weight"],
        raw_regions=props[f"{kind}_raw_region"].astype(np.int64),
        regions=props[f"{kind}_smooth_region"].astype(np.int64),
        curve_ids=props[f"{kind}_curve"].astype(np.int64),
        boundaries=boundaries,
        boundary_regions=boundary_regions,
        curves=curves,
        stats=summary["stats"][kind],
        timings=summary["kind_timings"][kind],
        cut_mesh=cut,
    )


def _counted(n: int, plural: str) -> str:
    """``n`` and the noun, singular for 1: "1 convex region", "3 ridges"."""
    return f"{n} {plural[:-1] if n == 1 else plural}"


def _plain(x: Any) -> Any:
    """``x`` with numpy scalars as Python numbers and every dictionary key a string, for JSON."""
    if isinstance(x, Mapping):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, numbers.Integral):
        return int(x)
    if isinstance(x, numbers.Real):
        return float(x)
    return x if x is None or isinstance(x, str) else str(x)


def _write_cut_mesh(path: Path, kind: str, cut: CutMesh) -> None:
    """A kind's cut mesh as :meth:`FeatureResult.save` writes it: the face's region as the int
    face property ``smooth_region``, the faces in the region's colour or the surface's."""
    from .io import write_ply

    colors = np.where((cut.face_region >= 0)[:, None], REGION_COLORS[kind], SURFACE)
    write_ply(
        path,
        cut.vertices,
        cut.faces,
        face_properties={"smooth_region": cut.face_region.astype(np.int32)},
        face_colors=colors.astype(np.uint8),
    )


def _captioned(picture: Image.Image, text: str) -> Image.Image:
    """``picture`` with ``text`` below it (:func:`meshlab_featreg.render.render_grid`)."""
    from PIL import Image

    from .render import render_grid

    with tempfile.TemporaryDirectory() as tmp:
        path = render_grid(
            Path(tmp) / "picture.png",
            [picture],
            columns=1,
            labels=[text],
            font_size=max(12, round(max(picture.width, picture.height) / 36)),
        )
        with Image.open(path) as im:
            return im.convert("RGB")


def _size(size: int | tuple[int, int]) -> tuple[int, int]:
    if isinstance(size, numbers.Integral) and not isinstance(size, bool):
        w = h = int(size)
    else:
        try:
            w, h = (int(x) for x in size)  # type: ignore[union-attr]
        except (TypeError, ValueError):
            raise ValueError(f"size must be a number of pixels or (width, height), got {size!r}") from None
    if not (16 <= w <= 16384 and 16 <= h <= 16384):
        raise ValueError(f"size must be 16 to 16384 pixels, got {size!r}")
    return w, h
