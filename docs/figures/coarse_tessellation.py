"""Coarse CAD tessellations (docs/images/coarse_tessellation.png): the registry's CAD parts as
modelled whose faces span from crease to crease (couplingdown, rotor), as given
(``refine="off"``) and with the default ``refine="auto"``, which runs the stages on a copy with
their long edges split; each caption gives the ridges' and ravines' recall against the model's
creases of at least 45 degrees, within one mean edge length of the mesh as given (as
``benchmarks/robustness.py --groups modelled`` measures them).

    .venv/bin/python docs/figures/coarse_tessellation.py [--out docs/images/coarse_tessellation.png]
"""

from __future__ import annotations

import sys
from pathlib import Path

import meshlab_featreg
from meshlab_featreg import analysis

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import REGISTRY, VIEWS, grid_with_strips, picture_arguments, shading  # noqa: E402

MESHES = ("couplingdown", "rotor")
COLUMNS = (("as given (refine=off)", "off"), ("refined (the default)", "auto"))


def main() -> int:
    args = picture_arguments(__doc__, "coarse_tessellation.png", 480)
    cells = []
    for name in MESHES:
        path = REGISTRY / f"{name}.off"
        for label, refine in COLUMNS:
            r = meshlab_featreg.extract(str(path), refine=refine)
            e = analysis.mean_edge_length(r.vertices, r.faces)
            truth = analysis.crease_segments(r.vertices, r.faces, 45.0)
            recall = " / ".join(
                f"{analysis.precision_recall(r.curves[k], truth[k], e, e / 4)[1]:.2f}" for k in r.kinds
            )
            caption = f"{name}, {label}: recall {recall}"
            picture = r.image(size=args.size, view=VIEWS.get(name), shading=shading(name))
            cells.append((name, picture, caption))
            print(caption, flush=True)
    grid_with_strips(args.out, cells, len(COLUMNS), "Coarse CAD tessellations: as given and refined", 18)
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
