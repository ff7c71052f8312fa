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
from pathlib import Path
from typing import IO, Iterator, Mapping, Sequence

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
def atomic_write(path: str | os.PathLike[str], mode: str = "w",
                 **open_args: object) -> Iterator[IO]:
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
    with atomic_write(path, "wb") as out:
        out.write(("\n".join(header) + "\n").encode("ascii"))
        out.write(rec.tobytes())
        out.write(frec.tobytes())



def write_obj_polylines(path: str | Path, polylines: Sequence[np.ndarray],
                        closed: Sequence[bool], ids: Sequence[int] | None = None) -> None:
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
    raw = Path(path).read_bytes()
    head, sep, body = raw.partition(b"end_header\n")
    if not sep or not head.startswith(b"ply"):
        raise ValueError(f"{path} is not a PLY file")
    types = {"double": "<f8", "float": "<f4", "int": "<i4", "uchar": "u1"}
    fields: list[tuple[str, str]] = []
    nv = nf = 0
    element = None
    for line in head.decode("ascii").splitlines():
        words = line.split()
        if words[:1] == ["format"] and words[1] != "binary_little_endian":
            raise ValueError(f"{path}: only binary little-endian PLY files are read")
        if words[:1] == ["element"]:
            element = words[1]
            if element == "vertex":
                nv = int(words[2])
            elif element == "face":
                nf = int(words[2])
        elif words[:1] == ["property"] and element == "vertex":
            fields.append((words[2], types[words[1]]))
    vrec = np.frombuffer(body, dtype=np.dtype(fields), count=nv)
    frec = np.frombuffer(body, dtype=np.dtype([("n", "u1"), ("i", "<i4", (3,))]), count=nf,
                         offset=vrec.nbytes)
    vertices = np.column_stack([vrec["x"], vrec["y"], vrec["z"]]).astype(float)
    props = {name: np.array(vrec[name]) for name, _ in fields if name not in ("x", "y", "z")}
    return vertices, np.array(frec["i"], dtype=np.int64), props
