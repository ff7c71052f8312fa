"""Headless software rendering of triangle meshes (numpy + Pillow, no display, no GPU).

The rasteriser is vectorised: triangles are grouped by the size of their pixel bounding box and
tested in batches against every pixel centre of their box (barycentric coordinates from
precomputed edge functions); the z-buffer is resolved with ``np.minimum.at``. Shading is Lambert
with ambient light and a light near the viewer, from interpolated vertex normals (or flat face
normals). Colours come from per-vertex RGB or from a per-vertex scalar through a colormap.
Polylines are drawn over the surface with a depth test against the z-buffer. The projection is
orthographic and fits the mesh's bounding sphere (or its projected bounding box); images are
supersampled and downscaled for anti-aliasing.

Main entry points: :func:`render_image` (a ``PIL.Image``), :func:`render_mesh` (a PNG file) and
:func:`render_grid` (several pictures tiled with captions); :func:`stack_pictures` puts pictures
one above the other and :func:`quantize_png` makes a PNG file smaller with a palette.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Union

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from .io import atomic_path
from .palette import SURFACE

#: A view: None (automatic, :func:`auto_view`), ``(azimuth, elevation)`` in degrees, or a
#: mapping with ``direction`` (a vector from the mesh towards the viewer; wins if given) or
#: ``azimuth`` and ``elevation`` (degrees, about +y: see :func:`direction_from_angles`),
#: optionally ``up`` (a vector kept upright in the picture, default +y).
View = Union[None, Sequence[float], Mapping[str, object]]
Color = Sequence[int]

_DEFAULT_SURFACE = SURFACE  # the suite's palette (meshlab_featreg.palette)
_EDGE_EPS = 1e-6  # barycentric tolerance: pixels on a shared edge go to both triangles
_BATCH_PIXELS = 1 << 21  # candidate pixels tested per batch

# Diverging blue-white-red (ColorBrewer RdBu, reversed) and a viridis approximation.
_CMAPS = {
    "featreg": np.array(
        [
            (5, 48, 97),
            (33, 102, 172),
            (67, 147, 195),
            (146, 197, 222),
            (209, 229, 240),
            (247, 247, 247),
            (253, 219, 199),
            (244, 165, 130),
            (214, 96, 77),
            (178, 24, 43),
            (103, 0, 31),
        ],
        dtype=float,
    ),
    "viridis": np.array(
        [
            (68, 1, 84),
            (72, 40, 120),
            (62, 74, 137),
            (49, 104, 142),
            (38, 130, 142),
            (31, 158, 137),
            (53, 183, 121),
            (109, 205, 89),
            (180, 222, 44),
            (253, 231, 37),
        ],
        dtype=float,
    ),
}
_DIVERGING = {"featreg"}


# ----------------------------------------------------------------------------------- colours


def colormap_names() -> list[str]:
    """Names accepted by the ``cmap`` arguments."""
    return sorted(_CMAPS)


def scalar_range(scalar: np.ndarray, cmap: str = "featreg", percentile: float = 98.0) -> tuple[float, float]:
    """The value range a colormap spans for ``scalar`` unless one is given.

    Diverging maps (``featreg``) get a range symmetric about 0, ``[-r, r]`` with ``r`` the given
    percentile of ``|scalar|`` (the maximum if that is 0, 1 if all values are 0), so that a few
    outliers do not wash out the picture. Sequential maps span the ``100 - percentile`` and
    ``percentile`` percentiles.
    """
    _check_cmap(cmap)
    s = np.asarray(scalar, dtype=float)
    s = s[np.isfinite(s)]
    if s.size == 0:
        return (-1.0, 1.0) if cmap in _DIVERGING else (0.0, 1.0)
    if cmap in _DIVERGING:
        a = np.abs(s)
        r = float(np.percentile(a, percentile))
        if r <= 0:
            r = float(a.max()) or 1.0
        return -r, r
    lo, hi = (float(v) for v in np.percentile(s, [100.0 - percentile, percentile]))
    if hi <= lo:
        lo, hi = float(s.min()), float(s.max())
        if hi <= lo:
            hi = lo + 1.0
    return lo, hi


def apply_colormap(
    values: np.ndarray, cmap: str = "featreg", value_range: tuple[float, float] | None = None
) -> np.ndarray:
    """Map scalar values to uint8 RGB, shape ``values.shape + (3,)``.

    Values outside ``value_range`` (default :func:`scalar_range`) are clamped; NaN maps to grey.
    """
    _check_cmap(cmap)
    v = np.asarray(values)
    lo, hi = value_range if value_range is not None else scalar_range(v, cmap)
    lut = _lut(cmap)
    scale = (len(lut) - 1) / (hi - lo if hi > lo else 1.0)
    t = (v - np.float32(lo)) * np.float32(scale)
    nan = np.isnan(t)
    t = np.nan_to_num(t, nan=0.0)
    i = np.clip(np.rint(t), 0, len(lut) - 1).astype(np.int64)
    rgb = lut[i]
    if nan.any():
        rgb[nan] = 128
    return rgb


def _lut(cmap: str, n: int = 1024) -> np.ndarray:
    """The colormap sampled at ``n`` evenly spaced points, uint8 (n, 3)."""
    table = _CMAPS[cmap]
    x = np.linspace(0.0, len(table) - 1, n)
    i = np.minimum(x.astype(np.int64), len(table) - 2)
    w = (x - i)[:, None]
    return np.clip(np.rint(table[i] * (1.0 - w) + table[i + 1] * w), 0, 255).astype(np.uint8)


def _check_cmap(cmap: str) -> None:
    if cmap not in _CMAPS:
        raise ValueError(f"unknown colormap {cmap!r}; choose one of {colormap_names()}")


# ------------------------------------------------------------------------------------ camera


@dataclass(frozen=True)
class Camera:
    """An orthographic camera: ``back`` points from the scene towards the viewer."""

    center: np.ndarray
    right: np.ndarray
    up: np.ndarray
    back: np.ndarray
    radius: float

    def project(self, points: np.ndarray, width: int, height: int, margin: float) -> np.ndarray:
        """Screen coordinates ``(x, y, depth)``: x to the right and y downwards in pixels (pixel
        ``(i, j)`` spans ``[i, i+1) x [j, j+1)``), depth growing away from the viewer."""
        p = np.asarray(points, dtype=float) - self.center
        s = self.pixels_per_unit(width, height, margin)
        return np.column_stack(
            [width / 2.0 + s * (p @ self.right), height / 2.0 - s * (p @ self.up), -(p @ self.back)]
        )

    def pixels_per_unit(self, width: int, height: int, margin: float) -> float:
        """Scale of the projection: ``radius`` maps to half the picture's smaller side, less
        the margin."""
        return 0.5 * min(width, height) * (1.0 - margin) / self.radius

    def fitted(self, points: np.ndarray, width: int, height: int) -> Camera:
        """The same view, centred on and scaled to the projected bounding box of ``points``
        instead of their bounding sphere (tighter framing, varies with the view)."""
        p = np.asarray(points, dtype=float) - self.center
        x, y = p @ self.right, p @ self.up
        hx, hy = 0.5 * float(np.ptp(x)), 0.5 * float(np.ptp(y))
        if hx <= 0 and hy <= 0:
            return self
        center = self.center + self.right * 0.5 * (x.max() + x.min()) + self.up * 0.5 * (y.max() + y.min())
        radius = min(width, height) / min(width / hx if hx > 0 else np.inf, height / hy if hy > 0 else np.inf)
        return Camera(center, self.right, self.up, self.back, float(radius))


def bounding_sphere(vertices: np.ndarray) -> tuple[np.ndarray, float]:
    """Centre (of the bounding box) and radius enclosing every vertex."""
    v = np.asarray(vertices, dtype=float)
    center = 0.5 * (v.min(axis=0) + v.max(axis=0))
    radius = float(np.sqrt(((v - center) ** 2).sum(axis=1).max()))
    return center, (radius if radius > 0 else 1.0)


def direction_from_angles(azimuth: float, elevation: float) -> np.ndarray:
    """Unit vector from the scene towards a viewer at the given angles (degrees), y up:
    azimuth 0 and elevation 0 look from +z, azimuth 90 from +x, elevation 90 from +y."""
    az, el = np.radians(azimuth), np.radians(elevation)
    return np.array([np.cos(el) * np.sin(az), np.sin(el), np.cos(el) * np.cos(az)])


def angles_from_direction(direction: Sequence[float]) -> tuple[float, float]:
    """Inverse of :func:`direction_from_angles`: ``(azimuth, elevation)`` in degrees."""
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    return (
        float(np.degrees(np.arctan2(d[0], d[2]))) + 0.0,  # + 0.0: no -0.0
        float(np.degrees(np.arcsin(np.clip(d[1], -1.0, 1.0)))) + 0.0,
    )


def make_camera(
    vertices: np.ndarray, direction: Sequence[float], up: Sequence[float] = (0.0, 1.0, 0.0)
) -> Camera:
    """Camera looking at the bounding sphere of ``vertices`` from ``direction`` (towards the
    viewer); ``up`` is kept as upright as possible in the picture."""
    center, radius = bounding_sphere(vertices)
    back = np.asarray(direction, dtype=float)
    back = back / np.linalg.norm(back)
    up_w = np.asarray(up, dtype=float)
    up_w = up_w / np.linalg.norm(up_w)
    if abs(float(up_w @ back)) > 0.999:  # looking along the up vector: keep -z (or +y) upright
        up_w = (
            np.array([0.0, 0.0, -np.sign(up_w @ back)]) if abs(up_w[2]) < 0.9 else np.array([0.0, 1.0, 0.0])
        )
    right = np.cross(up_w, back)
    right /= np.linalg.norm(right)
    return Camera(center, right, np.cross(back, right), back, radius)


def _candidate_directions(frame: np.ndarray | None = None) -> np.ndarray:
    """The 26 directions of the faces, edges and corners of a cube around the mesh, in pairs
    of opposite directions (the second half are the first half negated); the cube's axes are
    the world axes, or the rows of ``frame``."""
    g = np.array(np.meshgrid([-1, 0, 1], [-1, 0, 1], [-1, 0, 1], indexing="ij")).reshape(3, -1).T
    g = g[np.any(g != 0, axis=1)].astype(float)
    g = g / np.linalg.norm(g, axis=1, keepdims=True)
    return g if frame is None else g @ frame


def principal_axes(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """The principal axes of the surface (rows, by decreasing spread): eigenvectors of the
    area-weighted covariance of the face centres."""
    tri = vertices[faces]
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    centre = tri.mean(axis=1)
    w = area / max(area.sum(), 1e-300)
    mean = w @ centre
    d = centre - mean
    cov = (d * w[:, None]).T @ d
    values, vectors = np.linalg.eigh(cov)
    return vectors[:, ::-1].T


def _guess_up(vertices: np.ndarray) -> np.ndarray:
    """+y, or the axis of a bounding box more than 1.5 times longer along it than across."""
    extent = np.ptp(vertices, axis=0)
    k = int(np.argmax(extent))
    others = np.delete(extent, k)
    up = np.zeros(3)
    up[k if extent[k] > 1.5 * others.max() else 1] = 1.0
    return up


#: Above this many faces auto_view scores its candidate views on a vertex-clustered copy.
_VIEW_PROXY_FACES = 200_000


def _clustered(
    vertices: np.ndarray, faces: np.ndarray, flags: np.ndarray, cells: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vertex clustering (Rossignac and Borrel): the vertices merged per cell of a cubic grid of
    ``cells`` along the bounding box's longest side, each at its cell's mean; the faces whose
    corners fall in three cells, with their ``flags``. The copy keeps the shape at the scale of a
    cell, and the faces' orientation."""
    lo = vertices.min(axis=0)
    size = max(float(np.ptp(vertices, axis=0).max()) / cells, 1e-300)
    q = np.minimum(((vertices - lo) / size).astype(np.int64), cells)
    key = (q[:, 0] * (cells + 1) + q[:, 1]) * (cells + 1) + q[:, 2]
    _, cell = np.unique(key, return_inverse=True)
    cell = cell.reshape(-1)
    count = np.bincount(cell).astype(float)
    merged = np.column_stack([np.bincount(cell, weights=vertices[:, k]) / count for k in range(3)])
    fc = cell[faces]
    keep = (fc[:, 0] != fc[:, 1]) & (fc[:, 1] != fc[:, 2]) & (fc[:, 2] != fc[:, 0])
    return merged, fc[keep], flags[keep]


def auto_view(
    vertices: np.ndarray,
    faces: np.ndarray,
    up: Sequence[float] | None = None,
    resolution: int = 96,
    feature_faces: np.ndarray | None = None,
    feature_weight: float = 3.0,
) -> dict[str, object]:
    """The view that shows most of the mesh and of its features, as a mapping for the ``view``
    arguments.

    Candidates: the 26 axis and diagonal directions of the world axes and of the surface's
    principal axes (:func:`principal_axes`: the front of a face scan or of a flat part is along
    its thinnest axis). The score of a direction is the area of front-facing surface in its
    low-resolution z-buffered picture (back faces seen through holes of an open surface do not
    count), plus ``feature_weight`` times the area of the visible faces flagged in
    ``feature_faces`` (a boolean per face: the regions, so that a face is seen from the front
    and a part from the side that shows its features); views from below lose 15%, and views
    from above win near-ties. ``up`` (the direction kept upright in the picture) defaults to
    +y, or to the axis along which the mesh's bounding box is longest if it is more than 1.5
    times longer than along the other two."""
    v = np.asarray(vertices, dtype=float)
    f = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    up_w = np.asarray(up if up is not None else _guess_up(v), dtype=float)
    if len(f) == 0:
        return {
            "azimuth": 0.0,
            "elevation": 0.0,
            "direction": (0.0, 0.0, 1.0),
            "up": tuple(float(x) for x in up_w),
        }
    feature = np.zeros(len(f), dtype=bool) if feature_faces is None else np.asarray(feature_faces, dtype=bool)
    if len(f) > _VIEW_PROXY_FACES:
        # The candidates' pictures have resolution^2 pixels: a copy clustered at twice that
        # resolution shows the same, and has the same principal axes up to a cell (the 2M faces
        # of a 1M-vertex scan cost 7 of the 14 s of its picture, 2 s with the copy).
        v, f, feature = _clustered(v, f, feature, 2 * resolution)
    normals = _face_normals(v, f) * _outward(v, f)
    n_pix = resolution * resolution
    best, best_area = None, -1.0
    up_unit = up_w / max(np.linalg.norm(up_w), 1e-300)
    for frame in (None, principal_axes(v, f)):
        dirs = _candidate_directions(frame)
        for d in dirs[: len(dirs) // 2]:  # the other half are the opposite views of the same pass
            cam = make_camera(v, d, up_w)
            pix, depth, face, _ = _fragments(
                cam.project(v, resolution, resolution, 0.05), f, resolution, resolution
            )
            for sign in (1.0, -1.0):  # looking from -d is the mirror image with depth reversed
                fid, _ = _resolve(pix, sign * depth, face, n_pix)
                hit = fid[fid >= 0]
                front = normals[hit] @ (sign * cam.back) > 0
                area = float(
                    np.count_nonzero(front) + feature_weight * np.count_nonzero(front & feature[hit])
                )
                height = float(sign * d @ up_unit)
                area *= (1.0 + 0.02 * float(height > 1e-9)) * (0.85 if height < -0.3 else 1.0)
                if area > best_area:
                    best, best_area = sign * d, area
    if best is None:
        best = np.array([0.0, 0.0, 1.0])
    az, el = angles_from_direction(best)
    return {
        "azimuth": az,
        "elevation": el,
        "direction": tuple(float(x) for x in best),
        "up": tuple(float(x) for x in up_w),
    }


def resolve_camera(view: View, vertices: np.ndarray, faces: np.ndarray) -> Camera:
    """The camera for a ``view`` argument (see :data:`View`)."""
    if view is None:
        view = auto_view(vertices, faces)
    up: Sequence[float] = (0.0, 1.0, 0.0)
    if isinstance(view, Mapping):
        up = view.get("up", up)  # type: ignore[assignment]
        if "direction" in view:
            direction = np.asarray(view["direction"], dtype=float)
        else:
            direction = direction_from_angles(
                float(view.get("azimuth", 0.0)),  # type: ignore[arg-type]
                float(view.get("elevation", 0.0)),
            )  # type: ignore[arg-type]
    else:
        az, el = view
        direction = direction_from_angles(float(az), float(el))
    if not np.all(np.isfinite(direction)) or np.linalg.norm(direction) == 0:
        raise ValueError(f"invalid view direction {direction}")
    return make_camera(vertices, direction, up)


# -------------------------------------------------------------------------------- rasteriser


def _face_normals(vertices: np.ndarray, faces: np.ndarray, unit: bool = True) -> np.ndarray:
    a, b, c = (vertices[faces[:, i]] for i in range(3))
    n = np.cross(b - a, c - a)
    if unit:
        length = np.linalg.norm(n, axis=1, keepdims=True)
        n = n / np.where(length > 0, length, 1.0)
    return n


def _outward(vertices: np.ndarray, faces: np.ndarray) -> float:
    """+1, or -1 when the faces are oriented inwards (negative signed volume about the centre:
    a closed or nearly closed surface whose normals point inside)."""
    if len(faces) == 0:
        return 1.0
    p = vertices - vertices.mean(axis=0)
    a, b, c = (p[faces[:, i]] for i in range(3))
    volume = float(np.einsum("ij,ij->", a, np.cross(b, c)))
    return -1.0 if volume < 0 else 1.0


def _vertex_normals(
    vertices: np.ndarray, faces: np.ndarray, area_normals: np.ndarray | None = None
) -> np.ndarray:
    """Area-weighted vertex normals (``area_normals``: the faces' :func:`_face_normals` with
    ``unit=False``, if already known)."""
    fn = _face_normals(vertices, faces, unit=False) if area_normals is None else area_normals
    n = np.zeros_like(vertices)
    for i in range(3):
        for k in range(3):
            n[:, k] += np.bincount(faces[:, i], weights=fn[:, k], minlength=len(vertices))
    length = np.linalg.norm(n, axis=1, keepdims=True)
    return n / np.where(length > 0, length, 1.0)


def _edge_coefficients(tri: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per triangle (screen coordinates of its corners, shape (m, 3, 3)), barycentric
    coordinates and depth as affine functions of pixel position: ``coef[f, k] = (a, b, c)``
    with ``lambda_k = a x + b y + c`` for k = 0, 1, 2 and ``depth = a x + b y + c`` for k = 3.
    Returns ``(coef, valid)``, valid = non-degenerate."""
    z = tri[:, :, 2]
    x0, x1, x2 = tri[:, 0, 0], tri[:, 1, 0], tri[:, 2, 0]
    y0, y1, y2 = tri[:, 0, 1], tri[:, 1, 1], tri[:, 2, 1]
    area2 = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
    valid = np.abs(area2) > 1e-6  # seen edge-on: covers no pixel centre reliably
    inv = np.where(valid, 1.0, 0.0) / np.where(valid, area2, 1.0)
    coef = np.empty((len(tri), 4, 3))
    coef[:, 0] = np.column_stack([y1 - y2, x2 - x1, x1 * y2 - x2 * y1]) * inv[:, None]
    coef[:, 1] = np.column_stack([y2 - y0, x0 - x2, x2 * y0 - x0 * y2]) * inv[:, None]
    coef[:, 2] = np.column_stack([y0 - y1, x1 - x0, x0 * y1 - x1 * y0]) * inv[:, None]
    coef[:, 3] = np.einsum("fk,fkj->fj", z, coef[:, :3])
    return coef, valid


_BUCKETS = np.array(
    [
        1,
        2,
        3,
        4,
        6,
        8,
        12,
        16,
        24,
        32,
        48,
        64,
        96,
        128,
        192,
        256,
        384,
        512,
        768,
        1024,
        1536,
        2048,
        3072,
        4096,
        6144,
        8192,
    ]
)


def _fragments(
    screen: np.ndarray, faces: np.ndarray, width: int, height: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Every (pixel, depth, face) whose pixel centre lies in the face's projection, and the
    faces' :func:`_edge_coefficients` (zero for faces that cover no pixel centre). Triangles
    are grouped by the size of their pixel bounding box and each batch is tested against all
    pixel centres of its boxes at once."""
    empty = (np.zeros(0, np.int64), np.zeros(0), np.zeros(0, np.int64))
    coef = np.zeros((len(faces), 4, 3))
    if len(faces) == 0:
        return (*empty, coef)
    xs, ys = screen[:, 0][faces].T, screen[:, 1][faces].T
    with np.errstate(invalid="ignore"):  # (elementwise min/max: reductions over 3 are slow)
        bx0 = np.maximum(np.ceil(np.minimum(np.minimum(xs[0], xs[1]), xs[2]) - 0.5), 0)
        bx1 = np.minimum(np.floor(np.maximum(np.maximum(xs[0], xs[1]), xs[2]) - 0.5), width - 1)
        by0 = np.maximum(np.ceil(np.minimum(np.minimum(ys[0], ys[1]), ys[2]) - 0.5), 0)
        by1 = np.minimum(np.floor(np.maximum(np.maximum(ys[0], ys[1]), ys[2]) - 0.5), height - 1)
        idx = np.flatnonzero((bx1 >= bx0) & (by1 >= by0))  # covers a pixel centre (no NaN)
    c, valid = _edge_coefficients(screen[faces[idx]])
    keep = valid & np.isfinite(c).all(axis=(1, 2))
    idx, c = idx[keep], c[keep]
    if idx.size == 0:
        return (*empty, coef)
    coef[idx] = c
    bx0, by0 = bx0[idx].astype(np.int64), by0[idx].astype(np.int64)
    bw = bx1[idx].astype(np.int64) - bx0 + 1
    bh = by1[idx].astype(np.int64) - by0 + 1
    # Coefficients relative to the first pixel centre of each box: float32 is then accurate
    # enough over the box.
    c[:, :, 2] += c[:, :, 0] * (bx0 + 0.5)[:, None] + c[:, :, 1] * (by0 + 0.5)[:, None]
    c32 = c[:, :2].astype(np.float32)
    side = max(width, height)
    buckets = np.append(_BUCKETS[_BUCKETS < side], side)  # box sides, padded up to one of these
    kw = np.searchsorted(buckets, bw)
    kh = np.searchsorted(buckets, bh)
    key = kw * len(buckets) + kh
    order = np.argsort(key, kind="stable")
    bounds = np.flatnonzero(np.diff(key[order])) + 1
    out_pix, out_depth, out_face = [], [], []
    for group in np.split(order, bounds):
        gw, gh = int(buckets[kw[group[0]]]), int(buckets[kh[group[0]]])
        per_batch = max(1, _BATCH_PIXELS // (gw * gh))
        u = np.arange(gw, dtype=np.float32)
        v = np.arange(gh, dtype=np.float32)[:, None]
        for start in range(0, len(group), per_batch):
            g = group[start : start + per_batch]
            cg = c32[g, :, :, None, None]
            l0 = cg[:, 0, 0] * u + (cg[:, 0, 1] * v + cg[:, 0, 2])
            l1 = cg[:, 1, 0] * u + (cg[:, 1, 1] * v + cg[:, 1, 2])
            inside = (l0 >= -_EDGE_EPS) & (l1 >= -_EDGE_EPS) & (l0 + l1 <= 1.0 + _EDGE_EPS)
            if gw > 1:
                inside &= u < bw[g, None, None]
            if gh > 1:
                inside &= v < bh[g, None, None]
            t, j, i = np.nonzero(inside)
            if t.size == 0:
                continue
            tg = g[t]
            out_depth.append(c[tg, 3, 0] * i + c[tg, 3, 1] * j + c[tg, 3, 2])
            out_pix.append((by0[tg] + j) * width + bx0[tg] + i)
            out_face.append(idx[tg])
    if not out_pix:
        return (*empty, coef)
    return np.concatenate(out_pix), np.concatenate(out_depth), np.concatenate(out_face), coef


def _resolve(
    pix: np.ndarray, depth: np.ndarray, face: np.ndarray, n_pix: int
) -> tuple[np.ndarray, np.ndarray]:
    """Z-buffer: per pixel the nearest fragment's face (-1 if none) and depth (inf if none)."""
    zbuf = np.full(n_pix, np.inf)
    fid = np.full(n_pix, -1, dtype=np.int64)
    if pix.size:
        np.minimum.at(zbuf, pix, depth)
        win = depth <= zbuf[pix]
        fid[pix[win]] = face[win]
    return fid, zbuf


def rasterize(
    screen: np.ndarray, faces: np.ndarray, width: int, height: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Z-buffered visibility of triangles given in screen coordinates ``(x, y, depth)`` (see
    :meth:`Camera.project`; smaller depth is nearer). Returns ``(face_id, depth, coef)``:
    images of shape (height, width) with the visible face per pixel centre (-1 where none)
    and its depth (inf where none), and the per-face affine coefficients of barycentric
    coordinates and depth over the image (see :func:`_edge_coefficients`)."""
    pix, depth, face, coef = _fragments(
        screen, np.asarray(faces, dtype=np.int64).reshape(-1, 3), width, height
    )
    fid, zbuf = _resolve(pix, depth, face, width * height)
    return fid.reshape(height, width), zbuf.reshape(height, width), coef


# --------------------------------------------------------------------------------- polylines


def _disk_offsets(radius: float) -> tuple[np.ndarray, np.ndarray]:
    r = int(np.ceil(radius))
    dy, dx = np.mgrid[-r : r + 1, -r : r + 1]
    keep = dx**2 + dy**2 <= radius**2 + 1e-9
    return dx[keep], dy[keep]


def _draw_polylines(
    rgb: np.ndarray,
    depth: np.ndarray,
    polylines: Sequence[np.ndarray],
    colors: Sequence[Color],
    project,
    radius_px: float,
    tolerance: float,
) -> None:
    """Draw 3D polylines into ``rgb`` (h, w, 3 float) where they are not behind the surface by
    more than ``tolerance`` (depth units) at the pixel under each sample. Segments of all lines
    are sampled every half pixel at once."""
    h, w = depth.shape
    dx, dy = _disk_offsets(max(radius_px, 0.5))
    lines = [np.asarray(p, dtype=float).reshape(-1, 3) for p in polylines]
    if not any(len(p) for p in lines):
        return
    points = project(np.concatenate([p for p in lines if len(p)]))
    line_of = np.concatenate([np.full(len(p), i) for i, p in enumerate(lines) if len(p)])
    # Segment k joins points k and k + 1 of the same line; a lone point is a zero-length one.
    same = line_of[1:] == line_of[:-1]
    starts = np.flatnonzero(np.concatenate([same, [False]]))
    lone = np.flatnonzero(np.bincount(line_of, minlength=len(lines))[line_of] == 1)
    a = np.concatenate([starts, lone])
    b = np.concatenate([starts + 1, lone])
    length = np.linalg.norm(points[b, :2] - points[a, :2], axis=1)
    length = np.where(np.isfinite(length), length, 0.0)
    n = np.clip(np.ceil(length / 0.5), 1, 4 * (w + h)).astype(np.int64)  # half-pixel steps
    seg = np.repeat(np.arange(len(a)), n + 1)  # both ends of every segment
    t = (np.arange(len(seg)) - np.repeat(np.cumsum(n + 1) - (n + 1), n + 1)) / np.repeat(n, n + 1)
    samples = points[a[seg]] + (points[b[seg]] - points[a[seg]]) * t[:, None]
    color_of = np.asarray([tuple(c)[:3] for c in colors], dtype=np.float32)[line_of[a[seg]]]
    ok = np.all(np.isfinite(samples), axis=1)
    samples, color_of = samples[ok], color_of[ok]
    px = np.floor(samples[:, 0]).astype(np.int64)
    py = np.floor(samples[:, 1]).astype(np.int64)
    on = np.flatnonzero((px >= 0) & (px < w) & (py >= 0) & (py < h))
    vis = on[samples[on, 2] <= depth[py[on], px[on]] + tolerance]
    qx = (px[vis, None] + dx).ravel()
    qy = (py[vis, None] + dy).ravel()
    qc = np.repeat(color_of[vis], len(dx), axis=0)
    keep = (qx >= 0) & (qx < w) & (qy >= 0) & (qy < h)
    rgb[qy[keep], qx[keep]] = qc[keep]


# ----------------------------------------------------------------------------------- drawing


def render_image(
    vertices: np.ndarray,
    faces: np.ndarray,
    vertex_colors: np.ndarray | None = None,
    *,
    scalar: np.ndarray | None = None,
    cmap: str = "featreg",
    value_range: tuple[float, float] | None = None,
    polylines: Sequence[np.ndarray] | None = None,
    polyline_colors: Sequence[Color] | None = None,
    view: View = None,
    size: tuple[int, int] = (900, 900),
    background: Color = (255, 255, 255),
    supersample: int = 2,
    shading: str = "smooth",
    margin: float = 0.04,
    line_width: float = 2.0,
    line_tolerance: float = 0.01,
    ambient: float = 0.3,
    colorbar: bool = False,
    fit: str = "sphere",
    overlays: Sequence[Overlay] = (),
) -> Image.Image:
    """Render a triangle mesh to an RGB ``PIL.Image`` of ``size = (width, height)`` pixels.

    vertices: (n, 3) float; faces: (m, 3) int. Colours: ``vertex_colors`` (n, 3) uint8, else
    ``scalar`` (n,) through ``cmap`` (see :func:`apply_colormap`; ``value_range`` defaults to
    :func:`scalar_range`), else light grey. ``polylines``: (k, 3) arrays drawn ``line_width``
    pixels wide in ``polyline_colors`` (default black), hidden where they lie behind the surface
    by more than ``line_tolerance`` times the mesh's bounding diameter. ``view``: see
    :data:`View`; None picks one with :func:`auto_view`. ``shading``: ``"smooth"`` (lighting
    from vertex normals, interpolated) or ``"flat"`` (face normals). ``supersample``: render
    that many times larger and downscale (anti-aliasing; 1 turns it off). ``colorbar``: draw
    the scalar's colour scale below the mesh. ``fit``: ``"sphere"`` scales the picture to the
    mesh's bounding sphere (the same framing from every direction), ``"tight"`` to the mesh's
    projected bounding box; ``margin``: fraction of the picture left around it. ``overlays``:
    regions painted over the surface with exact borders (:class:`Overlay`: faces of a
    refinement of the same surface, e.g. a mesh cut along a region's boundary), lit as the
    surface; where two overlap, the later one's ``both`` colour (if set) wins.
    """
    v, f = _checked_mesh(vertices, faces)
    width, height = _checked_options(shading, size, fit)
    colors, values, rng = _surface_colors(len(v), vertex_colors, scalar, cmap, value_range)
    full_height = height
    if colorbar and rng is not None:  # keep a strip below the mesh for the colour bar
        height = max(1, height - _colorbar_height(width, full_height))
    ss = max(1, int(supersample))
    frame = _Frame.of(resolve_camera(view, v, f), v, width * ss, height * ss, margin, fit)
    surface = (colors, values, cmap, rng)
    rgb, depth = _shaded_surface(v, f, frame, background, (shading, ambient), surface, overlays)
    if polylines:
        _draw_polylines_over(
            rgb, depth, frame, polylines, polyline_colors, 0.5 * line_width * ss, line_tolerance
        )
    if ss > 1:
        rgb = sum(rgb[i::ss, j::ss] for i in range(ss) for j in range(ss)) / np.float32(ss * ss)
    img = Image.fromarray(np.clip(np.rint(rgb), 0, 255).astype(np.uint8), "RGB")
    if height != full_height:
        canvas = Image.new("RGB", (width, full_height), tuple(int(c) for c in background[:3]))
        canvas.paste(img, (0, 0))
        _draw_colorbar(canvas, cmap, rng, top=height)  # type: ignore[arg-type]
        img = canvas
    return img


def _checked_mesh(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(vertices, faces)`` as float (n, 3) and int64 (m, 3) arrays; ValueError for no vertex
    or a face index out of range."""
    v = np.asarray(vertices, dtype=float)
    if v.ndim != 2 or v.shape[1] != 3 or len(v) == 0:
        raise ValueError(f"vertices must have shape (n, 3) with n > 0, got {v.shape}")
    f = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    if f.size and (f.min() < 0 or f.max() >= len(v)):
        raise ValueError("faces refer to vertices that do not exist")
    return v, f


def _checked_options(shading: str, size: tuple[int, int], fit: str) -> tuple[int, int]:
    """``size`` as ``(width, height)`` integers; ValueError naming ``shading``, ``size`` or
    ``fit`` for a value :func:`render_image` does not take."""
    if shading not in ("smooth", "flat"):
        raise ValueError(f"shading must be 'smooth' or 'flat', got {shading!r}")
    width, height = (int(x) for x in size)
    if width < 1 or height < 1:
        raise ValueError(f"size must be positive, got {size}")
    if fit not in ("sphere", "tight"):
        raise ValueError(f"fit must be 'sphere' or 'tight', got {fit!r}")
    return width, height


@dataclass(frozen=True)
class _Frame:
    """The camera of a picture and its supersampled size: ``width`` x ``height`` pixels with
    ``margin`` left around the mesh."""

    camera: Camera
    width: int
    height: int
    margin: float

    @classmethod
    def of(
        cls, camera: Camera, vertices: np.ndarray, width: int, height: int, margin: float, fit: str
    ) -> _Frame:
        """The frame of ``camera``, fitted to the projected bounding box of ``vertices`` when
        ``fit`` is ``"tight"``."""
        return cls(
            camera.fitted(vertices, width, height) if fit == "tight" else camera, width, height, margin
        )

    def project(self, points: np.ndarray) -> np.ndarray:
        """Screen coordinates of ``points`` (:meth:`Camera.project`)."""
        return self.camera.project(points, self.width, self.height, self.margin)

    def depth_tolerance(self, fraction: float) -> float:
        """``fraction`` of the bounding diameter plus two pixels' worth of depth (mesh units):
        how far behind the surface a drawing at its depth may lie."""
        return fraction * 2.0 * self.camera.radius + 2.0 / self.camera.pixels_per_unit(
            self.width, self.height, self.margin
        )


def _shaded_surface(
    v: np.ndarray,
    f: np.ndarray,
    frame: _Frame,
    background: Color,
    light: tuple[str, float],
    surface: tuple[np.ndarray | None, np.ndarray | None, str, tuple[float, float] | None],
    overlays: Sequence[Overlay],
) -> tuple[np.ndarray, np.ndarray]:
    """``(rgb, depth)``: the lit surface over ``background`` as (H, W, 3) float32, with the
    overlays painted on it, and the z-buffer (H, W) (inf where no face is seen). ``light`` is
    ``(shading, ambient)``, ``surface`` :func:`_surface_colors`' ``(colors, values, cmap,
    value_range)``."""
    W, H = frame.width, frame.height
    fid, depth, coef = rasterize(frame.project(v), f, W, H)
    rgb = np.empty((H * W, 3), dtype=np.float32)
    rgb[:] = np.asarray(background, dtype=np.float32)[:3]
    pix = np.flatnonzero(fid.ravel() >= 0)
    if pix.size:
        face = fid.ravel()[pix]
        lighting = _lighting(v, f, frame.camera, *light, seen=np.unique(face))
        rgb[pix], lit = _shade(pix, face, W, f, coef, lighting, *surface)
        if overlays:
            tol = frame.depth_tolerance(1e-3)
            _paint_overlays(rgb, pix, lit, depth.ravel(), overlays, frame.project, W, H, tol)
    return rgb.reshape(H, W, 3), depth


def _draw_polylines_over(
    rgb: np.ndarray,
    depth: np.ndarray,
    frame: _Frame,
    polylines: Sequence[np.ndarray],
    polyline_colors: Sequence[Color] | None,
    radius_px: float,
    line_tolerance: float,
) -> None:
    """Draw ``polylines`` into ``rgb`` ``2 * radius_px`` (supersampled) pixels wide, in their
    colours (black for those without one), hidden where they lie behind the surface by more than
    ``line_tolerance`` times the bounding diameter."""
    line_colors = list(polyline_colors) if polyline_colors is not None else []
    line_colors += [(0, 0, 0)] * (len(polylines) - len(line_colors))
    # Depth is in mesh units; allow for the depth slope across a pixel or two as well.
    tol = frame.depth_tolerance(line_tolerance)
    _draw_polylines(rgb, depth, polylines, line_colors, frame.project, radius_px, tol)


def render_mesh(
    path: str | Path,
    vertices: np.ndarray,
    faces: np.ndarray,
    vertex_colors: np.ndarray | None = None,
    *,
    scalar: np.ndarray | None = None,
    cmap: str = "featreg",
    polylines: Sequence[np.ndarray] | None = None,
    polyline_colors: Sequence[Color] | None = None,
    view: View = None,
    size: tuple[int, int] = (900, 900),
    background: Color = (255, 255, 255),
    **options,
) -> Path:
    """Render a triangle mesh to the PNG file ``path`` and return its path.

    Same arguments as :func:`render_image` (further keyword options are passed on to it).
    """
    img = render_image(
        vertices,
        faces,
        vertex_colors,
        scalar=scalar,
        cmap=cmap,
        polylines=polylines,
        polyline_colors=polyline_colors,
        view=view,
        size=size,
        background=background,
        **options,
    )
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        img.save(tmp, format="PNG")
    return path


def _surface_colors(
    n: int, vertex_colors, scalar, cmap: str, value_range
) -> tuple[np.ndarray | None, np.ndarray | None, tuple[float, float] | None]:
    """``(rgb, values, value_range)``: per-vertex RGB floats to interpolate, or per-vertex
    scalar values to interpolate and map through ``cmap`` over ``value_range``."""
    if vertex_colors is not None:
        c = np.asarray(vertex_colors)
        if c.ndim != 2 or c.shape[0] != n or c.shape[1] not in (3, 4):
            raise ValueError(f"vertex_colors must have shape ({n}, 3), got {c.shape}")
        return c[:, :3].astype(np.float32), None, None
    if scalar is not None:
        s = np.asarray(scalar, dtype=float)
        if s.shape != (n,):
            raise ValueError(f"scalar must have shape ({n},), got {s.shape}")
        rng = tuple(float(x) for x in value_range) if value_range is not None else scalar_range(s, cmap)
        _check_cmap(cmap)
        return None, s.astype(np.float32), rng  # type: ignore[return-value]
    return np.broadcast_to(np.asarray(_DEFAULT_SURFACE, dtype=np.float32), (n, 3)), None, None


def _lighting(
    v: np.ndarray,
    f: np.ndarray,
    cam: Camera,
    shading: str,
    ambient: float,
    crease_degrees: float = 40.0,
    seen: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """``(intensity, back)``: light intensity per face corner, shape (m, 3, 2) (columns: seen
    from the front, seen from the back), and per face whether its back faces the viewer; only
    for the faces ``seen`` (indices; None: all), the others' rows left 0 (a picture of a large
    mesh sees a fraction of its faces).

    Smooth shading uses vertex normals except at corners where the vertex normal is more than
    ``crease_degrees`` away from the face normal (sharp creases, fans of a coarse CAD mesh),
    which keep the face normal. A key light above-left of the viewer and a weaker headlight,
    plus ambient light; the inside of an open surface is lit as a two-sided surface, slightly
    darker."""
    key = cam.back + 0.45 * cam.up - 0.35 * cam.right
    key /= np.linalg.norm(key)
    sign = _outward(v, f)
    area_normals = _face_normals(v, f, unit=False)
    rows = np.arange(len(f)) if seen is None else np.asarray(seen, dtype=np.int64)
    fn = area_normals[rows]
    length = np.linalg.norm(fn, axis=1, keepdims=True)
    fn = fn / np.where(length > 0, length, 1.0) * sign
    n = np.repeat(fn[:, None, :], 3, axis=1)  # (k, 3, 3): a normal per corner
    if shading == "smooth":
        vn = (_vertex_normals(v, f, area_normals) * sign)[f[rows]]
        smooth = np.einsum("mkj,mj->mk", vn, fn) > np.cos(np.radians(crease_degrees))
        n[smooth] = vn[smooth]

    def intensity(normals: np.ndarray) -> np.ndarray:
        return ambient + 0.6 * np.maximum(normals @ key, 0.0) + 0.25 * np.maximum(normals @ cam.back, 0.0)

    light = np.zeros((len(f), 3, 2), dtype=np.float32)
    back = np.zeros(len(f), dtype=bool)
    light[rows] = np.stack([intensity(n), 0.85 * intensity(-n)], axis=-1)
    back[rows] = fn @ cam.back < 0
    return light, back


def _shade(
    pix: np.ndarray,
    face: np.ndarray,
    width: int,
    f: np.ndarray,
    coef: np.ndarray,
    light: tuple[np.ndarray, np.ndarray],
    colors: np.ndarray | None,
    values: np.ndarray | None,
    cmap: str,
    rng,
) -> np.ndarray:
    """``(rgb, lit)``: RGB floats of the covered pixels ``pix`` whose visible face is ``face``
    (colours or scalar values interpolated with the pixel centre's barycentric coordinates,
    times the light) and the light intensity of each."""
    yi, xi = np.divmod(pix, width)
    x = xi.astype(np.float32) + np.float32(0.5)
    y = yi.astype(np.float32) + np.float32(0.5)
    c = coef[:, :2].reshape(-1, 6).astype(np.float32)[face]
    l0 = c[:, 0] * x + c[:, 1] * y + c[:, 2]
    l1 = c[:, 3] * x + c[:, 4] * y + c[:, 5]
    np.clip(l0, 0.0, 1.0, out=l0)
    np.clip(l1, 0.0, 1.0 - l0, out=l1)
    lam = np.column_stack([l0, l1, 1.0 - l0 - l1])
    corners = f[face]
    intensity, back = light
    side = back[face].astype(np.int64)
    lit = np.einsum("pk,pk->p", lam, intensity[face, :, side])
    if colors is None:
        s = np.einsum("pk,pk->p", lam, values[corners])
        rgb = apply_colormap(s, cmap, rng).astype(np.float32)
    else:
        rgb = np.einsum("pk,pkj->pj", lam, colors[corners])
    rgb *= lit[:, None]
    return np.clip(rgb, 0.0, 255.0, out=rgb), lit


@dataclass
class Overlay:
    """A region drawn over the surface: triangles (``vertices``, ``faces``) lying on it, in
    ``color``; ``both``: the colour where it overlaps an earlier overlay (None: its own)."""

    vertices: np.ndarray
    faces: np.ndarray
    color: Color
    both: Color | None = None


def _paint_overlays(
    rgb: np.ndarray,
    pix: np.ndarray,
    lit: np.ndarray,
    zbuf: np.ndarray,
    overlays: Sequence[Overlay],
    project,
    width: int,
    height: int,
    tol: float,
) -> None:
    """Paints the covered pixels ``pix`` (lit by ``lit``) where an overlay's triangles are at
    the surface's depth (within ``tol``: the same surface, not one seen through it)."""
    covered = np.zeros(width * height, dtype=np.int8)  # how many overlays cover each pixel
    for o in overlays:
        f = np.asarray(o.faces, dtype=np.int64).reshape(-1, 3)
        if len(f) == 0:
            continue
        _, odepth, _ = rasterize(project(np.asarray(o.vertices, dtype=float)), f, width, height)
        on = np.abs(odepth.ravel()[pix] - zbuf[pix]) <= tol
        at = pix[on]
        color = np.asarray(o.color, dtype=np.float32)[:3]
        if o.both is not None:
            both = covered[at] > 0
            rgb[at[both]] = np.asarray(o.both, dtype=np.float32)[:3] * lit[on][both, None]
            rgb[at[~both]] = color * lit[on][~both, None]
        else:
            rgb[at] = color * lit[on][:, None]
        covered[at] += 1
    np.clip(rgb, 0.0, 255.0, out=rgb)


def _font(size: int) -> ImageFont.ImageFont:
    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow without FreeType support for sized default fonts
        return ImageFont.load_default()


def _colorbar_height(width: int, height: int) -> int:
    """Height of the strip :func:`_draw_colorbar` draws into."""
    return max(int(0.12 * min(width, height)), 30)


def _draw_colorbar(img: Image.Image, cmap: str, value_range: tuple[float, float], top: int) -> None:
    """A horizontal colour bar with its end and middle values, in ``img`` below row ``top``."""
    w, h = img.size
    size = min(w, h)
    bar_w, bar_h = max(int(0.5 * w), 40), max(int(0.025 * size), 6)
    x0, y0 = (w - bar_w) // 2, top + max(int(0.015 * size), 3)
    lo, hi = value_range
    ramp = apply_colormap(np.linspace(lo, hi, bar_w), cmap, value_range)
    img.paste(Image.fromarray(np.repeat(ramp[None], bar_h, axis=0), "RGB"), (x0, y0))
    draw = ImageDraw.Draw(img)
    draw.rectangle([x0 - 1, y0 - 1, x0 + bar_w, y0 + bar_h], outline=(60, 60, 60))
    font = _font(max(int(0.032 * size), 10))
    labels = [(x0, f"{lo:.3g}"), (x0 + bar_w // 2, f"{0.5 * (lo + hi):.3g}"), (x0 + bar_w, f"{hi:.3g}")]
    for x, text in labels:
        tw = draw.textlength(text, font=font)
        draw.text((x - tw / 2, y0 + bar_h + 3), text, fill=(30, 30, 30), font=font)


def render_grid(
    path: str | Path,
    images: Sequence[Union[Image.Image, str, Path]],
    columns: int,
    labels: Sequence[str] | None = None,
    *,
    padding: int = 12,
    font_size: int = 22,
    background: Color = (255, 255, 255),
    title: str | None = None,
) -> Path:
    """Tile pictures (``PIL.Image`` objects or image files) into one PNG, ``columns`` per row,
    each with its caption below it (``labels``, may contain line breaks), under an optional
    ``title``; return the path.

    Cells take the size of the largest picture (wider if a caption needs it); pictures and
    captions are centred in their cell.
    """
    pics = [
        im.convert("RGB") if isinstance(im, Image.Image) else Image.open(im).convert("RGB") for im in images
    ]
    if not pics:
        raise ValueError("render_grid needs at least one picture")
    if columns < 1:
        raise ValueError(f"columns must be >= 1, got {columns}")
    texts = list(labels) if labels is not None else []
    if len(texts) > len(pics):
        raise ValueError(f"{len(texts)} labels for {len(pics)} pictures")
    texts += [""] * (len(pics) - len(texts))
    font = _font(font_size)
    measure = ImageDraw.Draw(Image.new("RGB", (1, 1)))

    def box(text: str) -> tuple[int, int, int, int]:
        if not text:
            return (0, 0, 0, 0)
        return tuple(
            int(round(b))
            for b in measure.multiline_textbbox((0, 0), text, font=font, spacing=4)  # type: ignore[return-value]
        )

    def draw_centered(draw: ImageDraw.ImageDraw, text: str, x: int, width: int, y: int) -> None:
        b = box(text)
        draw.multiline_text(
            (x + (width - (b[2] - b[0])) // 2 - b[0], y - b[1]),
            text,
            fill=(20, 20, 20),
            font=font,
            spacing=4,
            align="center",
        )

    cw = max(max(p.width for p in pics), max(box(t)[2] - box(t)[0] for t in texts))
    ch = max(p.height for p in pics)
    lh = max((box(t)[3] - box(t)[1] + padding) if t else 0 for t in texts)
    th = (box(title)[3] - box(title)[1] + padding) if title else 0
    cols = min(columns, len(pics))
    rows = -(-len(pics) // cols)
    width = max(cols * cw + (cols + 1) * padding, (box(title)[2] + 2 * padding) if title else 0)
    left = (width - (cols * cw + (cols + 1) * padding)) // 2
    out = Image.new(
        "RGB", (width, th + rows * (ch + lh) + (rows + 1) * padding), tuple(int(c) for c in background[:3])
    )
    draw = ImageDraw.Draw(out)
    if title:
        draw_centered(draw, title, 0, width, padding)
    for k, (pic, text) in enumerate(zip(pics, texts)):
        r, col = divmod(k, cols)
        x = left + padding + col * (cw + padding)
        y = th + padding + r * (ch + lh + padding)
        out.paste(pic, (x + (cw - pic.width) // 2, y + (ch - pic.height) // 2))
        if text:
            draw_centered(draw, text, x, cw, y + ch + padding // 2)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        out.save(tmp, format="PNG")
    return path


def stack_pictures(path: str | Path, pictures: Sequence[Union[Image.Image, str, Path]]) -> Path:
    """Pictures (``PIL.Image`` objects or image files) one above the other, centred on a white
    background, into the PNG ``path``; return the path."""
    images = [
        im.convert("RGB") if isinstance(im, Image.Image) else Image.open(im).convert("RGB") for im in pictures
    ]
    if not images:
        raise ValueError("stack_pictures needs at least one picture")
    width = max(im.width for im in images)
    out = Image.new("RGB", (width, sum(im.height for im in images)), (255, 255, 255))
    y = 0
    for im in images:
        out.paste(im, ((width - im.width) // 2, y))
        y += im.height
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        out.save(tmp, format="PNG", optimize=True)
    return path


def quantize_png(path: str | Path, colors: int = 256) -> Path:
    """Rewrite a PNG with an adaptive palette of ``colors`` colours (median cut, no dithering):
    a third of the size of a shaded picture's RGB file, without visible loss. Returns the path."""
    path = Path(path)
    with Image.open(path) as im:
        q = im.convert("RGB").quantize(
            colors=colors, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE
        )
    with atomic_path(path) as tmp:
        q.save(tmp, format="PNG", optimize=True)
    return path
