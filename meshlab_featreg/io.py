"""Writing meshes with several per-vertex values in one file (pymeshlab saves one custom
attribute per call through flags; these writers save any number of them), and polylines as
Wavefront OBJ line elements, one segment per ``l`` line."""
from __future__ import annotations

from pathlib import Path
from typing import Mapping, Sequence

import numpy as np


def write_ply(path: str | Path, vertices: np.ndarray, faces: np.ndarray | None = None,
              vertex_properties: Mapping[str, np.ndarray] | None = None,
              vertex_colors: np.ndarray | None = None) -> None:
    """Write a binary little-endian PLY that MeshLab and pymeshlab read.

    vertices: (n, 3) float, written as double; faces: (m, 3) int or None (a point cloud);
    vertex_properties: name -> (n,) array, one property each: an int property for an integer
    array (ids), a double one otherwise (MeshLab reads the one named ``quality`` as vertex
    quality; other readers, e.g. plyfile, trimesh or Open3D, read them all);
    vertex_colors: (n, 3) or (n, 4) uint8.
    """
    v = np.ascontiguousarray(vertices, dtype="<f8")
    if v.ndim != 2 or v.shape[1] != 3:
        raise ValueError(f"vertices must have shape (n, 3), got {v.shape}")
    n = len(v)
    props = dict(vertex_properties or {})
    fields = [("x", "<f8"), ("y", "<f8"), ("z", "<f8")]
    for name, values in props.items():
        values = np.asarray(values)
        if values.shape != (n,):
            raise ValueError(f"vertex property {name!r} must have shape ({n},)")
        fields.append((name, "<i4" if np.issubdtype(values.dtype, np.integer) else "<f8"))
    if vertex_colors is not None:
        c = np.asarray(vertex_colors, dtype=np.uint8)
        if c.shape not in ((n, 3), (n, 4)):
            raise ValueError(f"vertex_colors must have shape ({n}, 3) or ({n}, 4)")
        fields += [(ch, "u1") for ch in ("red", "green", "blue", "alpha")[: c.shape[1]]]
    rec = np.empty(n, dtype=fields)
    rec["x"], rec["y"], rec["z"] = v[:, 0], v[:, 1], v[:, 2]
    for name, values in props.items():
        rec[name] = values
    if vertex_colors is not None:
        for i, ch in enumerate(("red", "green", "blue", "alpha")[: c.shape[1]]):
            rec[ch] = c[:, i]

    f = np.zeros((0, 3), dtype="<i4") if faces is None else np.ascontiguousarray(faces, dtype="<i4")
    if f.ndim != 2 or f.shape[1] != 3:
        raise ValueError(f"faces must have shape (m, 3), got {f.shape}")
    frec = np.empty(len(f), dtype=[("n", "u1"), ("i", "<i4", (3,))])
    frec["n"], frec["i"] = 3, f

    kinds = {"<f8": "double", "<i4": "int", "u1": "uchar"}
    header = ["ply", "format binary_little_endian 1.0", "comment written by meshlab-featreg",
              f"element vertex {n}"]
    header += [f"property {kinds[t]} {name}" for name, t in fields]
    header += [f"element face {len(f)}", "property list uchar int vertex_indices", "end_header"]
    with open(path, "wb") as out:
        out.write(("\n".join(header) + "\n").encode("ascii"))
        out.write(rec.tobytes())
        out.write(frec.tobytes())



def write_obj_polylines(path: str | Path, polylines: Sequence[np.ndarray],
                        closed: Sequence[bool]) -> None:
    """Write polylines as a Wavefront OBJ file of ``v`` lines and one ``l a b`` line per segment.

    One line per segment because MeshLab's OBJ reader (and so pymeshlab's) takes only the first
    two indices of an ``l`` line: ``l 1 2 3 4`` would read back as one edge. The segments of a
    polyline follow each other, so ``l`` lines that share their ends chain back into it.

    polylines: (k, 3) float arrays of points in order; closed: one flag per polyline, True to
    join its last point back to its first (the last segment then ends at the first point's
    index; the point is not repeated). A polyline of a single point is written as a vertex
    without a line.
    """
    lines = list(polylines)
    flags = [bool(c) for c in closed]
    if len(flags) != len(lines):
        raise ValueError(f"{len(flags)} closed flags for {len(lines)} polylines")
    out = ["# written by meshlab-featreg", f"# {len(lines)} polylines"]
    elements = []
    first = 1  # OBJ indices start at 1
    for points, is_closed in zip(lines, flags):
        p = np.asarray(points, dtype=float)
        if p.size == 0:
            p = np.zeros((0, 3))
        if p.ndim != 2 or p.shape[1] != 3:
            raise ValueError(f"polyline points must have shape (k, 3), got {np.shape(points)}")
        out += [f"v {x:.17g} {y:.17g} {z:.17g}" for x, y, z in p]
        index = list(range(first, first + len(p)))
        if is_closed and len(index) > 1:
            index.append(first)
        elements += [f"l {a} {b}" for a, b in zip(index, index[1:])]
        first += len(p)
    with open(path, "w", encoding="ascii") as f:
        f.write("\n".join(out + elements) + "\n")
