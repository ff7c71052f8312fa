"""Stage 1 demo: convex and concave feature weights of a sample mesh, as a PLY and a PNG.

Run ``python -m meshlab_featreg.demo --out DIR [--mesh FILE]``. It writes
``DIR/<name>_feature_weights.ply`` (vertex properties ``quality`` = ``convex_weight``,
``convex_weight`` and ``concave_weight``, with the filter's default normalization) and
``DIR/<name>_feature_weights.png`` (both weights rendered side by side, red = positive).
"""
from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import NoReturn, Sequence

import numpy as np

DEFAULT_MESH = Path("sample_meshes") / "registry" / "lion-head.off"
KINDS = (("convex", 0), ("concave", 1))


class _Parser(argparse.ArgumentParser):
    """Argument errors as one line and exit status 1."""

    def error(self, message: str) -> NoReturn:
        self.exit(1, f"{self.prog}: error: {message}\n")


@dataclass
class Stage1Result:
    name: str
    vertices: np.ndarray
    faces: np.ndarray
    weights: dict[str, np.ndarray]


def default_mesh() -> Path:
    """The repository's lion-head when it can be found (above the current folder or above this
    package, for a package installed in the repository's virtual environment), else
    pymeshlab's own bunny sample."""
    for base in (Path.cwd(), *Path.cwd().parents, *Path(__file__).resolve().parents):
        candidate = base / DEFAULT_MESH
        if candidate.is_file():
            return candidate
    import pymeshlab

    bunny = Path(pymeshlab.__file__).parent / "tests" / "sample_meshes" / "bunny.obj"
    if bunny.is_file():
        return bunny
    raise FileNotFoundError(f"no sample mesh found ({DEFAULT_MESH} or {bunny}); pass --mesh FILE")


def run_stage1(mesh: Path) -> Stage1Result:
    """Load ``mesh`` and compute both feature weights with the default normalization."""
    import pymeshlab

    import meshlab_featreg

    meshlab_featreg.load()
    if not mesh.is_file():
        raise FileNotFoundError(f"mesh file {mesh} does not exist")
    ms = pymeshlab.MeshSet()
    try:
        ms.load_new_mesh(str(mesh))
    except pymeshlab.PyMeshLabException as e:
        raise ValueError(f"cannot read {mesh}: {e}") from None
    m = ms.current_mesh()
    m.compact()
    if m.vertex_number() == 0 or m.face_number() == 0:
        raise ValueError(f"{mesh} has no triangles")
    weights = {}
    for kind, code in KINDS:
        ms.compute_scalar_feature_weights_by_hinge_angle(feature_kind=code)
        weights[kind] = np.array(ms.current_mesh().vertex_scalar_array(), dtype=float)
    m = ms.current_mesh()
    return Stage1Result(mesh.stem, np.array(m.vertex_matrix()), np.array(m.face_matrix()), weights)


def write_outputs(result: Stage1Result, out: Path, size: int = 700) -> tuple[Path, Path]:
    """Write the PLY and the PNG of :func:`run_stage1`'s result into ``out``."""
    from .io import write_ply
    from .render import auto_view, render_grid, render_image

    out.mkdir(parents=True, exist_ok=True)
    w = result.weights
    ply = out / f"{result.name}_feature_weights.ply"
    write_ply(ply, result.vertices, result.faces,
              {"quality": w["convex"], "convex_weight": w["convex"],
               "concave_weight": w["concave"]})
    view = auto_view(result.vertices, result.faces)
    pictures = [render_image(result.vertices, result.faces, scalar=w[kind], view=view,
                             value_range=(-1.0, 1.0), size=(size, size), colorbar=True,
                             fit="tight")
                for kind, _ in KINDS]
    png = render_grid(out / f"{result.name}_feature_weights.png", pictures, columns=2,
                      labels=[f"{result.name}: {kind} weight (red = {kind} feature)"
                              for kind, _ in KINDS])
    return ply, png


def summary(result: Stage1Result) -> str:
    """One line: min / max / mean weight per kind."""
    parts = [f"{kind} min {w.min():.3f} max {w.max():.3f} mean {w.mean():.3f}"
             for kind, w in result.weights.items()]
    return (f"{result.name}: {len(result.vertices)} vertices, {len(result.faces)} faces; "
            + "; ".join(parts))


def main(argv: Sequence[str] | None = None) -> int:
    parser = _Parser(prog="python -m meshlab_featreg.demo",
                     description="Compute the stage 1 convex and concave feature weights of a "
                                 "mesh and write them as a PLY file and a PNG picture.")
    parser.add_argument("--out", required=True, type=Path, metavar="DIR",
                        help="output folder (created if missing)")
    parser.add_argument("--mesh", type=Path, metavar="FILE",
                        help="input mesh (default: sample_meshes/registry/lion-head.off of the "
                             "repository, else pymeshlab's bunny sample)")
    args = parser.parse_args(argv)
    try:
        mesh = args.mesh if args.mesh is not None else default_mesh()
        result = run_stage1(mesh)
        ply, png = write_outputs(result, args.out)
    except Exception as e:  # any failure: one clear line, no traceback
        message = " ".join(str(e).split()) or type(e).__name__  # pymeshlab's are multi-line
        print(f"{parser.prog}: error: {message}", file=sys.stderr)
        return 1
    print(ply)
    print(png)
    print(summary(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
