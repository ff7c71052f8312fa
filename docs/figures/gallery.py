"""Render the README's gallery with the Python API: for each registry mesh,
:func:`meshlab_featreg.extract` (both kinds, default parameters or ``--preset``) and
:meth:`FeatureResult.render` (convex regions red, concave blue, ridges and ravines drawn over
them, the counts below) into ``docs/images/gallery_<mesh>.png``.

Run from the repository after ``make setup``::

    .venv/bin/python docs/figures/gallery.py

``--mesh NAME`` (repeatable) picks other registry meshes, ``--out DIR`` writes elsewhere,
``--size N`` sets the picture size, ``--preset NAME`` a row of Table 2. It prints the seconds of
each stage and of the picture per mesh.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from common import IMAGES, VIEWS, registry_path, shading

import meshlab_featreg
from meshlab_featreg.render import quantize_png

MESHES = ("lion-head", "mannequin-devil", "man", "fandisk", "rotor", "bunny00")
#: Picture size per mesh as (width, height) factors of --size (the man is tall).
SHAPES = {"man": (0.75, 1.0)}


def render_mesh(name: str, out: Path, size: int, preset: str | None) -> tuple[Path, str]:
    """Extract and render one registry mesh; return the picture's path and a line of timings."""
    result = meshlab_featreg.extract(registry_path(name), preset=preset, cut_mesh=True)  # exact borders
    fw, fh = SHAPES.get(name, (1.0, 1.0))
    start = time.perf_counter()
    png = result.render(
        out / f"gallery_{name}.png",
        view=VIEWS.get(name),
        size=(int(fw * size), int(fh * size)),
        shading=shading(name),
        caption=True,
    )
    seconds = time.perf_counter() - start
    quantize_png(png)  # an adaptive palette: a third of the size, no visible loss
    t = result.timings
    line = (
        f"{name}: {len(result.vertices)} vertices; extract "
        + ", ".join(f"{k} {v:.3f}" for k, v in t.items())
        + f" (total {sum(t.values()):.3f} s); picture {seconds:.2f} s"
    )
    return png, line


def main() -> int:
    """Render the gallery pictures; print their paths and timings."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--mesh",
        action="append",
        metavar="NAME",
        help=f"registry mesh (repeatable; default: {', '.join(MESHES)})",
    )
    parser.add_argument("--out", type=Path, default=IMAGES, metavar="DIR")
    parser.add_argument("--size", type=int, default=640, metavar="N")
    parser.add_argument("--preset", metavar="NAME", help="a row of Table 2 (default: defaults)")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    for name in args.mesh or MESHES:
        png, line = render_mesh(name, args.out, args.size, args.preset)
        print(png)
        print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
