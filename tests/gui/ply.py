"""Reading the vertex element of a binary little-endian PLY file (what MeshLab exports) into
numpy arrays, one per property, with no third-party PLY library."""

from __future__ import annotations

from pathlib import Path

import numpy as np

_TYPES = {
    "char": "i1",
    "int8": "i1",
    "uchar": "u1",
    "uint8": "u1",
    "short": "<i2",
    "int16": "<i2",
    "ushort": "<u2",
    "uint16": "<u2",
    "int": "<i4",
    "int32": "<i4",
    "uint": "<u4",
    "uint32": "<u4",
    "float": "<f4",
    "float32": "<f4",
    "double": "<f8",
    "float64": "<f8",
}

#: vcg's per-vertex flag bit for "selected" (vcg/simplex/vertex/base.h, SELECTED = 0x0020).
VCG_SELECTED = 0x0020


def read_vertices(path: str | Path) -> dict[str, np.ndarray]:
    """The vertex properties of a PLY file as {name: array}; the vertex element must come first
    and have scalar properties only (true for MeshLab's exporter)."""
    data = Path(path).read_bytes()
    end = data.find(b"end_header")
    if not data.startswith(b"ply") or end < 0:
        raise ValueError(f"{path}: not a PLY file")
    header = data[:end].decode("ascii", errors="replace").splitlines()
    body = data[data.index(b"\n", end) + 1 :]
    if "format binary_little_endian 1.0" not in header:
        raise ValueError(f"{path}: only binary little-endian PLY is read here")
    fields, count, in_vertex, seen_element = [], 0, False, False
    for line in header:
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "element":
            if in_vertex:
                break
            if parts[1] != "vertex" and not seen_element:
                raise ValueError(f"{path}: the vertex element is not the first one")
            seen_element = True
            in_vertex = parts[1] == "vertex"
            count = int(parts[2]) if in_vertex else count
        elif parts[0] == "property" and in_vertex:
            if parts[1] == "list":
                raise ValueError(f"{path}: list property {parts[-1]} in the vertex element")
            fields.append((parts[2], _TYPES[parts[1]]))
    rec = np.frombuffer(body, dtype=np.dtype(fields), count=count)
    return {name: rec[name].copy() for name, _ in fields}


def selection(vertices: dict[str, np.ndarray]) -> np.ndarray:
    """Per-vertex selection from the exported vcg flags."""
    if "flags" not in vertices:
        raise ValueError("the PLY file has no vertex flags (tick Vert > Flags when exporting)")
    return (vertices["flags"].astype(np.int64) & VCG_SELECTED) != 0
