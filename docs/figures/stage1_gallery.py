"""Render the stage 1 README figures into docs/images/.

- ``stage1_weights.png``: convex and concave feature weights with the defaults (scale 2.5,
  typical bending) on five registry meshes.
- ``stage1_normalization.png``: convex weights in radians next to the robust scale, on the
  lion-head, the fandisk and a Loop-subdivided lion-head (edges 4x shorter), with one colour
  scale for all radian pictures: radians shrink with refinement, the robust scale does not.

Run from the repository after ``make setup``: ``.venv/bin/python docs/figures/stage1_gallery.py``
(``--out DIR`` writes elsewhere, ``--size N`` sets the size of each picture).
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pymeshlab
from common import IMAGES, VIEWS, load_registry_mesh

import meshlab_featreg
from meshlab_featreg.names import KIND_CODES, KINDS
from meshlab_featreg.render import render_grid, render_image

MESHES = ("lion-head", "mannequin-devil", "fandisk", "rotor", "bunny00")
RADIANS, ROBUST, TYPICAL = 0, 1, 2  # stage 1's normalization (TYPICAL: the default)
LOOP_ITERATIONS = 2  # each halves the edge length: 4x shorter edges, 16x more faces


@dataclass
class Weights:
    """Stage 1's weights of one kind on a mesh, and the radians per weight unit (1 for
    radians)."""

    vertices: np.ndarray
    faces: np.ndarray
    values: np.ndarray
    scale: float


def weights(ms: pymeshlab.MeshSet, kind: str, normalization: int = ROBUST) -> Weights:
    """Stage 1 for ``kind`` on the current mesh of ``ms``, with the given normalization."""
    result = ms.compute_scalar_feature_weights_by_hinge_angle(
        feature_kind=KIND_CODES[kind], normalization=normalization
    )
    m = ms.current_mesh()
    return Weights(
        m.vertex_matrix(),
        m.face_matrix(),
        m.vertex_scalar_array().copy(),
        float(result["scale"]) if normalization == ROBUST else 1.0,
    )


def weights_figure(out: Path, size: int) -> Path:
    """``stage1_weights.png``: both kinds' weights (the defaults) on every mesh of ``MESHES``."""
    names = list(MESHES)
    pictures: list = [None] * (2 * len(names))
    labels = [""] * (2 * len(names))
    for col, name in enumerate(names):
        ms = load_registry_mesh(name)
        for row, kind in enumerate(KINDS):
            w = weights(ms, kind, TYPICAL)
            k = row * len(names) + col
            pictures[k] = render_image(
                w.vertices,
                w.faces,
                scalar=w.values,
                view=VIEWS[name],
                value_range=(-1.0, 1.0),
                size=(size, size),
                fit="tight",
            )
            labels[k] = f"{name}: {kind}\n{len(w.vertices)} vertices"
    return render_grid(
        out / "stage1_weights.png",
        pictures,
        columns=len(names),
        labels=labels,
        title="Stage 1 feature weights with the defaults (scale 2.5, typical bending): "
        "red 1 = strongest feature of that kind, white 0",
    )


def normalization_figure(out: Path, size: int) -> Path:
    """``stage1_normalization.png``: convex weights in radians (one colour scale) and with the
    robust scale, on the lion-head, the fandisk and a Loop-subdivided lion-head."""
    rows = [("lion-head", 0), ("fandisk", 0), ("lion-head", LOOP_ITERATIONS)]
    radians_range = None
    pictures, labels = [], []
    for name, iterations in rows:
        ms = load_registry_mesh(name, iterations)
        rad = weights(ms, "convex", RADIANS)
        rob = weights(ms, "convex", ROBUST)
        if radians_range is None:  # one colour scale for every radian picture
            radians_range = rob.scale
        n = len(rad.vertices)
        mesh = f"{name}, {iterations} Loop iterations" if iterations else name
        for w, vrange, text in (
            (rad, radians_range, f"in radians, colour scale \u00b1{radians_range:.2f} rad"),
            (rob, 1.0, f"/ robust scale s = {rob.scale:.3f} rad, colour scale \u00b11"),
        ):
            pictures.append(
                render_image(
                    w.vertices,
                    w.faces,
                    scalar=w.values,
                    view=VIEWS[name],
                    value_range=(-vrange, vrange),
                    size=(size, size),
                    colorbar=True,
                    fit="tight",
                )
            )
            labels.append(f"{mesh} ({n} vertices)\nconvex hinge angle {text}")
    return render_grid(
        out / "stage1_normalization.png",
        pictures,
        columns=2,
        labels=labels,
        title="Convex weights in radians (left, one colour scale) and with the robust scale (right)",
    )


def main() -> int:
    """Render both figures; print their paths and seconds."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=IMAGES)
    parser.add_argument("--size", type=int, default=480, help="pixels per picture")
    args = parser.parse_args()
    meshlab_featreg.load()
    args.out.mkdir(parents=True, exist_ok=True)
    for make in (weights_figure, normalization_figure):
        start = time.perf_counter()
        path = make(args.out, args.size)
        print(f"{path} ({time.perf_counter() - start:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
