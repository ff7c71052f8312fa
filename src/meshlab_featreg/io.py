"""Writing meshes with several per-vertex values in one file (pymeshlab saves one custom
attribute per call through flags; these writers save any number of them), and polylines as
Wavefront OBJ line elements, one segment per ``l`` line.

Every file is written atomically (:func:`atomic_path`): under a temporary name in the same
folder, then renamed over the final name with ``os.replace``, so that a reader (or a process
killed while writing) never sees a truncated file: the final name holds the old file or the
complete new one.
"""

from __future__ import annotations

import contextlib
import os
import secrets
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import IO

import numpy as np

#: Part of every temporary file name: ``.<stem>.featreg-tmp-<token><suffix>`` beside the final
#: file (:func:`remove_temporaries` deletes the ones a killed process left behind).
TMP_MARK = ".featreg-tmp-"


def _temporary_name(path: Path) -> Path:
    """A new name in ``path``'s folder, hidden, with ``path``'s extension kept last (writers
    that choose the format by the extension, e.g. PIL, still see it)."""
    return path.with_name(f".{path.stem}{TMP_MARK}{secrets.token_hex(6)}{path.suffix}")


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str], fsync: bool = True) -> Iterator[Path]:
    """Yield a temporary path beside ``path`` to write the file to; when the block ends
    without an exception the file is flushed to disk (``fsync``) and renamed to ``path`` with
    ``os.replace`` (atomic within a filesystem); on an exception it is deleted and ``path`` is
    left as it was.

    >>> with atomic_path("out/picture.png") as tmp:   # doctest: +SKIP
    ...     image.save(tmp, format="PNG")
    """
    final = Path(path)
    tmp = _temporary_name(final)
    try:
        yield tmp
        if fsync:
            fd = os.open(tmp, os.O_RDONLY)
            try:
                os.fsync(fd)
            finally:
                os.close(fd)
        os.replace(tmp, final)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


@contextlib.contextmanager
def atomic_write(path: str | os.PathLike[str], mode: str = "w", **open_args: object) -> Iterator[IO]:
    """``open(path, mode)`` for writing, atomically (:func:`atomic_path`): the file appears
    under its name complete, or not at all. ``mode``: ``"w"`` or ``"wb"``; ``open_args`` go to
    :func:`open` (``encoding``, ``newline``)."""
    if mode not in ("w", "wb"):
        raise ValueError(f"mode must be 'w' or 'wb', got {mode!r}")
    with atomic_path(path) as tmp:
        with open(tmp, mode.replace("w", "x"), **open_args) as f:  # type: ignore[call-overload]
            yield f


def write_text_atomic(path: str | os.PathLike[str], text: str, encoding: str = "utf-8") -> Path:
    """Write ``text`` to ``path`` atomically; return the path."""
    with atomic_write(path, "w", encoding=encoding) as f:
        f.write(text)
    return Path(path)


def remove_temporaries(folder: str | os.PathLike[str]) -> list[Path]:
    """Delete the temporary files of :func:`atomic_path` left in ``folder`` by a process that
    was killed while writing (not while another process still writes there); return them."""
    removed = []
    for tmp in Path(folder).glob(f".*{TMP_MARK}*"):
        if tmp.is_file():
            with contextlib.suppress(FileNotFoundError):
                tmp.unlink()
                removed.append(tmp)
    return removed


def write_ply(
    path: str | Path,
    vertices: np.ndarray,
    faces: np.ndarray | None = None,
    vertex_properties: Mapping[str, np.ndarray] | None = None,
    vertex_colors: np.ndarray | None = None,
    face_properties: Mapping[str, np.ndarray] | None = None,
    face_colors: np.ndarray | None = None,
) -> None:
    """Write a binary little-endian PLY that MeshLab and pymeshlab read.

    vertices: (n, 3) float, written as double; faces: (m, 3) int or None (a point cloud);
    vertex_properties: name -> (n,) array, one property each: an int property for an integer
    array (ids), a double one otherwise (MeshLab reads the one named ``quality`` as vertex
    quality; other readers, e.g. plyfile, trimesh or Open3D, read them all);
    vertex_colors: (n, 3) or (n, 4) uint8; face_properties and face_colors: the same per face.
    """
    v = np.ascontiguousarray(vertices, dtype="<f8")
    if v.ndim != 2 or v.shape[1] != 3:
        raise ValueError(f"vertices must have shape (n, 3), got {v.shape}")
    n = len(v)
    rec = _records(
        [("x", "<f8"), ("y", "<f8"), ("z", "<f8")],
        n,
        "vertex",
        {"x": v[:, 0], "y": v[:, 1], "z": v[:, 2], **dict(vertex_properties or {})},
        vertex_colors,
    )
    f = np.zeros((0, 3), dtype="<i4") if faces is None else np.ascontiguousarray(faces, dtype="<i4")
    if f.ndim != 2 or f.shape[1] != 3:
        raise ValueError(f"faces must have shape (m, 3), got {f.shape}")
    frec = _records(
        [("n", "u1"), ("i", "<i4", (3,))],
        len(f),
        "face",
        {"n": np.full(len(f), 3), "i": f, **dict(face_properties or {})},
        face_colors,
    )

    _write_binary_ply(path, [], [("vertex", rec), ("face", frec)])


_PLY_TYPES = {"<f8": "double", "<i4": "int", "|u1": "uchar"}


def _write_binary_ply(
    path: str | Path, comments: Sequence[str], elements: Sequence[tuple[str, np.ndarray]]
) -> None:
    """Write the record arrays ``elements`` (``(name, records)``, in order) as a binary
    little-endian PLY, atomically; a ``face`` element's first two fields (count and indices) are
    its vertex list."""
    header = ["ply", "format binary_little_endian 1.0", "comment written by meshlab-featreg"]
    header += [f"comment {c}" for c in comments]
    for name, rec in elements:
        header.append(f"element {name} {len(rec)}")
        fields = rec.dtype.descr
        if name == "face":
            header.append("property list uchar int vertex_indices")
            fields = fields[2:]
        header += [f"property {_PLY_TYPES[field[1]]} {field[0]}" for field in fields]
    header.append("end_header")
    with atomic_write(path, "wb") as out:
        out.write(("\n".join(header) + "\n").encode("ascii"))
        for _, rec in elements:
            out.write(rec.tobytes())


def _records(
    fields: list, n: int, element: str, values: Mapping[str, np.ndarray], colors: np.ndarray | None
) -> np.ndarray:
    """One PLY element as a record array: the given fields, then one property per other entry of
    ``values`` (int for integer arrays, double otherwise), then the colour channels."""
    fields = list(fields)
    given = {name for name, *_ in fields}
    for name, array in values.items():
        if name in given:
            continue
        array = np.asarray(array)
        if array.shape != (n,):
            raise ValueError(f"{element} property {name!r} must have shape ({n},)")
        fields.append((name, "<i4" if np.issubdtype(array.dtype, np.integer) else "<f8"))
    channels: tuple[str, ...] = ()
    if colors is not None:
        c = np.asarray(colors, dtype=np.uint8)
        if c.shape not in ((n, 3), (n, 4)):
            raise ValueError(f"{element}_colors must have shape ({n}, 3) or ({n}, 4)")
        channels = ("red", "green", "blue", "alpha")[: c.shape[1]]
        fields += [(ch, "u1") for ch in channels]
    rec = np.empty(n, dtype=fields)
    for name, array in values.items():
        rec[name] = array
    for i, ch in enumerate(channels):
        rec[ch] = c[:, i]
    return rec


def write_obj_polylines(
    path: str | Path,
    polylines: Sequence[np.ndarray],
    closed: Sequence[bool],
    ids: Sequence[int] | None = None,
) -> None:
    """Write polylines as a Wavefront OBJ file of ``v`` lines and one ``l a b`` line per segment.

    One line per segment because MeshLab's OBJ reader (and so pymeshlab's) takes only the first
    two indices of an ``l`` line: ``l 1 2 3 4`` would read back as one edge. The segments of a
    polyline follow each other, so ``l`` lines that share their ends chain back into it.

    polylines: (k, 3) float arrays of points in order; closed: one flag per polyline, True to
    join its last point back to its first (the last segment then ends at the first point's
    index; the point is not repeated). A polyline of a single point is written as a vertex
    without a line. ids: one integer per polyline (its region or curve id), written as a
    ``# polyline <id> closed|open`` comment before its points, which other readers skip and
    :func:`read_obj_polylines` reads.
    """
    lines = list(polylines)
    flags = [bool(c) for c in closed]
    if len(flags) != len(lines):
        raise ValueError(f"{len(flags)} closed flags for {len(lines)} polylines")
    tags = list(range(len(lines))) if ids is None else [int(i) for i in ids]
    if len(tags) != len(lines):
        raise ValueError(f"{len(tags)} ids for {len(lines)} polylines")
    out = ["# written by meshlab-featreg", f"# {len(lines)} polylines"]
    elements = []
    first = 1  # OBJ indices start at 1
    for points, is_closed, tag in zip(lines, flags, tags):
        p = np.asarray(points, dtype=float)
        if p.size == 0:
            p = np.zeros((0, 3))
        if p.ndim != 2 or p.shape[1] != 3:
            raise ValueError(f"polyline points must have shape (k, 3), got {np.shape(points)}")
        out.append(f"# polyline {tag} {'closed' if is_closed else 'open'} {len(p)}")
        out += [f"v {x:.17g} {y:.17g} {z:.17g}" for x, y, z in p]
        index = list(range(first, first + len(p)))
        if is_closed and len(index) > 1:
            index.append(first)
        elements += [f"l {a} {b}" for a, b in zip(index, index[1:])]
        first += len(p)
    with atomic_write(path, "w", encoding="ascii") as f:
        f.write("\n".join(out + elements) + "\n")


def write_ply_polylines(
    path: str | Path,
    polylines: Sequence[np.ndarray],
    closed: Sequence[bool],
    ids: Sequence[int] | None = None,
) -> None:
    """Write polylines as a binary PLY edge mesh: the points as vertices (with the int properties
    ``polyline``, the polyline's index in the file, ``id``, its region or curve id, and the uchar
    ``closed``), one ``edge`` element (``vertex1``, ``vertex2``) per segment, a closed polyline's
    last segment ending at its first point. MeshLab and pymeshlab read it as an edge layer and
    trimesh as a ``Path3D`` (which trimesh does not do with OBJ ``l`` lines);
    :func:`read_ply_polylines` reads the polylines back. Arguments as :func:`write_obj_polylines`."""
    lines = [np.asarray(p, dtype=float).reshape(-1, 3) for p in polylines]
    flags = [bool(c) for c in closed]
    tags = list(range(len(lines))) if ids is None else [int(i) for i in ids]
    if len(flags) != len(lines) or len(tags) != len(lines):
        raise ValueError(f"{len(flags)} closed flags and {len(tags)} ids for {len(lines)} polylines")
    sizes = np.array([len(p) for p in lines], dtype=np.int64)
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
    edges = []
    for start, size, is_closed in zip(starts, sizes, flags):
        index = np.arange(start, start + size)
        if is_closed and size > 1:
            index = np.append(index, start)
        edges.append(np.column_stack([index[:-1], index[1:]]))
    e = np.vstack(edges).astype("<i4") if edges else np.zeros((0, 2), dtype="<i4")
    rec = _records(
        [("x", "<f8"), ("y", "<f8"), ("z", "<f8")],
        int(sizes.sum()),
        "vertex",
        {
            **dict(zip("xyz", (np.vstack(lines) if lines else np.zeros((0, 3))).T)),
            "polyline": np.repeat(np.arange(len(lines)), sizes).astype(np.int32),
            "id": np.repeat(np.array(tags, dtype=np.int32), sizes),
            "closed": np.repeat(np.array(flags, dtype=np.uint8), sizes),
        },
        None,
    )
    edges = np.empty(len(e), dtype=[("vertex1", "<i4"), ("vertex2", "<i4")])
    edges["vertex1"], edges["vertex2"] = e[:, 0], e[:, 1]
    _write_binary_ply(path, [f"{len(lines)} polylines"], [("vertex", rec), ("edge", edges)])


def read_ply_polylines(path: str | Path) -> list[tuple[np.ndarray, bool, int]]:
    """The polylines of a PLY file that :func:`write_ply_polylines` wrote: (points, closed, id)
    per polyline, the points without the closing repeat."""
    vertices, _, props, _ = read_ply_elements(path)
    which = props["polyline"].astype(np.int64)
    out = []
    for i in range(int(which.max()) + 1 if len(which) else 0):
        at = np.flatnonzero(which == i)
        if at.size == 0:
            raise ValueError(f"{path}: polyline {i} has no point")
        out.append((vertices[at], bool(props["closed"][at[0]]), int(props["id"][at[0]])))
    return out


def read_obj_polylines(path: str | Path) -> list[tuple[np.ndarray, bool, int]]:
    """The polylines of an OBJ file that :func:`write_obj_polylines` wrote: (points, closed, id)
    per polyline, the points without the closing repeat."""
    polylines: list[tuple[np.ndarray, bool, int]] = []
    current: list[list[float]] | None = None
    for line in Path(path).read_text(encoding="ascii").splitlines():
        words = line.split()
        if words[:2] == ["#", "polyline"] and len(words) >= 4:
            current = []
            polylines.append((current, words[3] == "closed", int(words[2])))  # type: ignore[arg-type]
        elif words[:1] == ["v"] and current is not None:
            current.append([float(x) for x in words[1:4]])
    return [(np.array(p, dtype=float).reshape(-1, 3), closed, tag) for p, closed, tag in polylines]


def read_ply(path: str | Path) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """Vertices (n, 3), triangles (m, 3) and the other scalar vertex properties of a binary
    little-endian PLY that :func:`write_ply` wrote (double, float, int and uchar properties)."""
    vertices, faces, props, _ = read_ply_elements(path)
    return vertices, faces, props


def read_ply_elements(
    path: str | Path,
) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray], dict[str, np.ndarray]]:
    """As :func:`read_ply`, and the scalar face properties (colour channels included) too."""
    raw = Path(path).read_bytes()
    head, sep, body = raw.partition(b"end_header\n")
    if not sep or not head.startswith(b"ply"):
        raise ValueError(f"{path} is not a PLY file")
    types = {"double": "<f8", "float": "<f4", "int": "<i4", "uchar": "u1"}
    fields: dict[str, list] = {"vertex": [], "face": [("n", "u1"), ("i", "<i4", (3,))]}
    count = {"vertex": 0, "face": 0}
    element = None
    for line in head.decode("ascii").splitlines():
        words = line.split()
        if words[:1] == ["format"] and words[1] != "binary_little_endian":
            raise ValueError(f"{path}: only binary little-endian PLY files are read")
        if words[:1] == ["element"]:
            element = words[1]
            count[element] = int(words[2])
        elif words[:1] == ["property"] and element in fields and words[1] != "list":
            fields[element].append((words[2], types[words[1]]))
    vrec = np.frombuffer(body, dtype=np.dtype(fields["vertex"]), count=count["vertex"])
    frec = np.frombuffer(body, dtype=np.dtype(fields["face"]), count=count["face"], offset=vrec.nbytes)
    vertices = np.column_stack([vrec["x"], vrec["y"], vrec["z"]]).astype(float)
    props = {f[0]: np.array(vrec[f[0]]) for f in fields["vertex"] if f[0] not in ("x", "y", "z")}
    face_props = {f[0]: np.array(frec[f[0]]) for f in fields["face"][2:]}
    return vertices, np.array(frec["i"], dtype=np.int64), props, face_props
