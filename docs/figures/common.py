"""What the figure scripts of docs/figures share: where the registry meshes are, the views picked
by hand for them, which meshes are CAD parts (flat-shaded), long strips or shown in part, and the
grid of square pictures with strips below it. The geometry the figures need is the package's
(:mod:`meshlab_featreg.analysis`, :mod:`meshlab_featreg.contours`, :mod:`meshlab_featreg.render`).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np
import pymeshlab
from PIL import Image

from meshlab_featreg.analysis import faces_above
from meshlab_featreg.render import View, render_grid, stack_pictures

REPO = Path(__file__).resolve().parents[2]
REGISTRY = REPO / "sample_meshes" / "registry"
IMAGES = REPO / "docs" / "images"

#: Hand-picked views of the registry meshes (direction towards the viewer, and the axis kept
#: upright); the others get the automatic view.
VIEWS: dict[str, View] = {
    "lion-head": {"direction": (-0.5, 0.3, 1.0), "up": (0, 1, 0)},
    "mannequin-devil": {"direction": (0.5, -1.0, 0.25), "up": (0, 0, 1)},
    "fandisk": {"direction": (1.0, -1.0, 0.9), "up": (0, 0, 1)},
    "rotor": {"direction": (-1.0, -1.0, 1.0), "up": (0, 0, 1)},
    "bunny00": {"direction": (0.35, 0.3, 1.0), "up": (0, 1, 0)},
    "man": {"direction": (0.3, -1.0, 0.1), "up": (0, 0, 1)},
    "blade": {"direction": (0.0, 0.15, 1.0), "up": (-1, 0, 0)},
    "anchor_dense": {"direction": (1.0, 0.8, 1.2), "up": (0, 1, 0)},
    "couplingdown": {"direction": (0.6, 1.0, 0.8), "up": (0, 0, 1)},
    "fandisk_large": {"direction": (1.0, -1.0, 0.9), "up": (0, 0, 1)},
}
#: The CAD parts: flat-shaded (smooth shading smears the fans of thin triangles along their
#: creases).
CAD_MESHES = ("fandisk", "rotor", "blade", "anchor_dense", "couplingdown", "fandisk_large")
#: Long and thin meshes: drawn as a strip across the whole figure.
WIDE_MESHES = ("blade",)
#: Tall meshes shown in part: (up axis, fraction of the extent from the top).
UPPER_PARTS: dict[str, tuple[int, float]] = {"man": (2, 0.5)}
#: The light colours of the regions cut along their contours (stages 3 and 4), and the surface.
LIGHT_REGION = {"convex": (246, 170, 160), "concave": (165, 195, 245)}
LIGHT_SURFACE = (208, 208, 212)


def registry_path(name: str) -> Path:
    """The file of the registry mesh ``name``; exits with a message when it is missing."""
    path = REGISTRY / f"{name}.off"
    if not path.is_file():
        sys.exit(f"error: {path} is missing: run 'make meshes'")
    return path


def load_registry_mesh(name: str, loop_iterations: int = 0) -> pymeshlab.MeshSet:
    """A MeshSet with the registry mesh ``name`` (compacted), Loop-subdivided ``loop_iterations``
    times (each halves the edge length)."""
    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(str(registry_path(name)))
    ms.current_mesh().compact()
    if loop_iterations:
        ms.meshing_surface_subdivision_loop(
            iterations=loop_iterations, threshold=pymeshlab.PercentageValue(0.0)
        )
    return ms


def picture_arguments(doc: str, picture: str, size: int) -> argparse.Namespace:
    """The options of a before/after figure script: ``--out`` (default IMAGES / ``picture``)
    and ``--size`` (pixels of a tile, default ``size``); ``doc``'s first paragraph describes it."""
    ap = argparse.ArgumentParser(description=doc.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=IMAGES / picture)
    ap.add_argument("--size", type=int, default=size)
    return ap.parse_args()


def shading(name: str) -> str:
    """``"flat"`` for the CAD parts, ``"smooth"`` for the others."""
    return "flat" if name in CAD_MESHES else "smooth"


def upper_faces(name: str, vertices: np.ndarray, faces: np.ndarray) -> np.ndarray | None:
    """The faces shown of a mesh: None (all), or for a tall mesh (``UPPER_PARTS``) those in the
    upper part of its extent along its up axis (a mask)."""
    if name not in UPPER_PARTS:
        return None
    return faces_above(vertices, faces, *UPPER_PARTS[name])


def upper_part_text(name: str) -> str:
    """`` (upper 50 %)`` for a mesh shown in part, else nothing: for captions."""
    return f" (upper {100 * UPPER_PARTS[name][1]:g} %)" if name in UPPER_PARTS else ""


def plural(n: int, word: str) -> str:
    """``n`` and ``word``, with an s unless n is 1."""
    return f"{n} {word}{'' if n == 1 else 's'}"


def tile_size(name: str, size: int, columns: int) -> tuple[int, int]:
    """Picture size of a mesh: square, or for a long thin mesh a strip as wide as ``columns``
    squares."""
    if name in WIDE_MESHES:
        return columns * size, max(size // 3, 120)
    return size, size


def grid_with_strips(
    path: Path, cells: Iterable[tuple[str, Image.Image, str]], columns: int, title: str, font_size: int = 22
) -> Path:
    """A grid of square pictures with ``title`` above and any strips of long thin meshes
    below it, each with its caption, into the PNG ``path``. ``cells``: ``(mesh name, picture,
    caption)``."""
    cells = list(cells)
    squares = [(p, c) for n, p, c in cells if n not in WIDE_MESHES]
    strips = [(p, c) for n, p, c in cells if n in WIDE_MESHES]
    with tempfile.TemporaryDirectory() as tmp:
        parts = [
            render_grid(
                Path(tmp) / "grid.png",
                [p for p, _ in squares],
                columns=columns,
                labels=[c for _, c in squares],
                title=title,
                font_size=font_size,
            )
        ]
        for k, (picture, caption) in enumerate(strips):
            parts.append(
                render_grid(
                    Path(tmp) / f"strip{k}.png", [picture], columns=1, labels=[caption], font_size=font_size
                )
            )
        return stack_pictures(path, parts)


def markdown_table(header: Sequence[str], align: str, rows: Iterable[Sequence[object]]) -> str:
    """A Markdown table: the ``header`` cells, one letter of ``align`` per column (``l`` left,
    ``r`` right) and the ``rows``, each cell as ``str`` writes it."""

    def line(cells: Sequence[object]) -> str:
        """One row of the table."""
        return "| " + " | ".join(str(c) for c in cells) + " |"

    separator = "|" + "".join("---|" if a == "l" else "---:|" for a in align)
    return "\n".join([line(header), separator, *(line(r) for r in rows)])
