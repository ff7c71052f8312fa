"""Stage 1's ``denoise_iterations`` on very noisy scans (docs/images/denoise_before_after.png):
registry meshes with noise of 0.3 mean edge lengths along the normals, without denoising
(``denoise_iterations=0``) and with the defaults (automatic: this noise is denoised), next to the
clean mesh with the defaults (not denoised); each caption gives the convex and concave selected
area's IoU with the clean mesh's regions and the iterations applied.

    .venv/bin/python docs/figures/denoise_before_after.py [--out docs/images/denoise_before_after.png]
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import meshlab_featreg
from meshlab_featreg import analysis

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import REGISTRY, VIEWS, grid_with_strips, picture_arguments  # noqa: E402

MESHES = ("lion-head", "bunny00", "mannequin-devil")
NOISE = 0.3
COLUMNS = (
    ("clean, defaults", False, {}),
    ("noise 0.3 e, denoise_iterations=0", True, {"denoise_iterations": 0}),
    ("noise 0.3 e, defaults", True, {}),
)


def iou(area: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    union = area[a | b].sum()
    return float(area[a & b].sum() / union) if union > 0 else 1.0


def main() -> int:
    args = picture_arguments(__doc__, "denoise_before_after.png", 420)
    cells = []
    for name in MESHES:
        r0 = meshlab_featreg.extract(str(REGISTRY / f"{name}.off"))
        v, f = r0.vertices, r0.faces
        noisy = analysis.add_normal_noise(v, f, NOISE, seed=3)
        area = analysis.vertex_areas(v, f)
        for label, with_noise, params in COLUMNS:
            r = meshlab_featreg.extract((noisy, f), **params) if with_noise else r0
            overlap = " / ".join(
                f"{iou(area, r0.regions[k] >= 0, r.regions[k] >= 0):.2f}" for k in ("convex", "concave")
            )
            used = r.by_kind["convex"].stats["weights"]["denoise_iterations_used"]
            caption = f"{name}, {label}" + (f": IoU {overlap}" if with_noise else "") + f" (denoised {used}x)"
            cells.append((name, r.image(size=args.size, view=VIEWS.get(name)), caption))
            print(caption, flush=True)
    grid_with_strips(
        args.out,
        cells,
        len(COLUMNS),
        "Noise of 0.3 e: without denoising and with the defaults (automatic denoising)",
        18,
    )
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
