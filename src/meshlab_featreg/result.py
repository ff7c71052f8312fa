"""The result of :func:`meshlab_featreg.extract` on one mesh (:class:`FeatureResult`): its arrays
per kind, counts and summary, the files it saves and reads back (:func:`read_result`), and its
pictures."""

from __future__ import annotations

import json
import numbers
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from . import palette
from .layers import Boundary, CutMesh
from .names import CURVE_NAMES, KINDS

if TYPE_CHECKING:
    from PIL import Image

    from .render import View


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
        kinds = ", ".join(
            f"{kind}: {int(self.regions[kind].max()) + 1 if kind in self.regions else 0} "
            f"regions, {len(self.curves.get(kind, []))} {CURVE_NAMES[kind]}"
            for kind in self.kinds
        )
        return (
            f"<FeatureResult {self.name!r}: {len(self.vertices)} vertices, {len(self.faces)} faces; {kinds}>"
        )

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

        return {
            "mesh": self.name,
            "source": self.source,
            "vertices": int(len(self.vertices)),
            "faces": int(len(self.faces)),
            "kinds": list(self.kinds),
            "preset": self.preset,
            "params": plain(self.params),
            "counts": self.counts(),
            "timings": plain(self.timings),
            "kind_timings": plain(self.kind_timings),
            "stats": plain(self.stats),
        }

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
        from .io import (
            write_obj_polylines,
            write_ply,
            write_ply_polylines,
            write_text_atomic,
        )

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
        files = [
            (f"_{k}_boundaries.{polylines}", self.boundaries[k], self.boundary_regions[k]) for k in self.kinds
        ]
        files += [
            (f"_{CURVE_NAMES[k]}.{polylines}", self.curves[k], range(len(self.curves[k]))) for k in self.kinds
        ]
        for suffix, lines, ids in files:
            closed = [_closed(p) for p in lines]
            path = named(suffix)
            writers[polylines](path, [p[:-1] if c else p for p, c in zip(lines, closed)], closed, list(ids))
            paths.append(path)
        for kind, cut in self.cut_meshes.items():
            path = named(f"_{kind}_regions_cut.ply")
            colors = np.where((cut.face_region >= 0)[:, None], REGION_COLORS[kind], SURFACE)
            write_ply(
                path,
                cut.vertices,
                cut.faces,
                face_properties={"smooth_region": cut.face_region.astype(np.int32)},
                face_colors=colors.astype(np.uint8),
            )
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
        inside = {
            k: self.regions[k] >= 0 if k in self.regions else np.zeros(len(self.vertices), dtype=bool)
            for k in KINDS
        }
        for kind in KINDS:
            rgb[inside[kind]] = REGION_COLORS[kind]
        rgb[inside["convex"] & inside["concave"]] = BOTH_COLOR
        return rgb

    def image(
        self,
        view: View = None,
        size: int | tuple[int, int] = 900,
        boundaries: bool = False,
        shading: str = "smooth",
        line_width: float | None = None,
        caption: bool | str = False,
    ) -> Image.Image:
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
        overlays = [
            Overlay(
                cut.vertices, cut.faces[cut.face_region >= 0], REGION_COLORS[kind], BOTH_COLOR if i else None
            )
            for i, (kind, cut) in enumerate(self.cut_meshes.items())
        ]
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
                view=view,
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
        text = caption if isinstance(caption, str) else self.caption()
        with tempfile.TemporaryDirectory() as tmp:
            path = render_grid(
                Path(tmp) / "picture.png",
                [picture],
                columns=1,
                labels=[text],
                font_size=max(12, round(max(width, height) / 36)),
            )
            from PIL import Image

            with Image.open(path) as im:
                return im.convert("RGB")

    def caption(self) -> str:
        """Two lines: the mesh and the region and curve counts per kind."""
        c = self.counts()
        parts = [f"{c[k]['regions']} {k} regions, {c[k]['curves']} {CURVE_NAMES[k]}" for k in self.kinds]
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
    result = FeatureResult(
        summary["mesh"], vertices, faces, kinds, summary["params"], summary["preset"], summary["source"]
    )
    result.timings, result.kind_timings = summary["timings"], summary["kind_timings"]
    result.stats = summary["stats"]

    def polylines(stem: str) -> tuple[list[np.ndarray], list[int]]:
        ply = prefix.with_name(prefix.name + stem + ".ply")  # save(polylines="ply")
        read = read_ply_polylines(ply) if ply.is_file() else read_obj_polylines(named(stem + ".obj"))
        return (
            [np.vstack([p, p[:1]]) if closed else p for p, closed, _ in read],
            [tag for _, _, tag in read],
        )

    for kind in kinds:
        result.weights[kind] = props[f"{kind}_weight"]
        result.raw_regions[kind] = props[f"{kind}_raw_region"].astype(np.int64)
        result.regions[kind] = props[f"{kind}_smooth_region"].astype(np.int64)
        result.curve_ids[kind] = props[f"{kind}_curve"].astype(np.int64)
        result.boundaries[kind], result.boundary_regions[kind] = polylines(f"_{kind}_boundaries")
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
            raise ValueError(f"size must be a number of pixels or (width, height), got {size!r}") from None
    if not (16 <= w <= 16384 and 16 <= h <= 16384):
        raise ValueError(f"size must be 16 to 16384 pixels, got {size!r}")
    return w, h
