"""Before/after pictures of the robust weights (docs/images/robust_before_after.png): noisy and
irregular meshes with the parameters of the previous release (Eq. 1 with the robust scale, no
vertex floor, no minimum curve length) against today's defaults.

    .venv/bin/python docs/figures/robust_before_after.py [--out docs/images/robust_before_after.png]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from PIL import Image, ImageDraw

import meshlab_featreg
from meshlab_featreg import analysis

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "sample_meshes"))
import synthetic  # noqa: E402

#: The defaults of the release before the weights at a scale.
BEFORE = dict(scale=0.0, normalization=1, min_region_vertices=0, min_curve_length=0.0, spur_width_factor=1.0)


def cases() -> list[tuple[str, tuple]]:
    fandisk = ROOT / "sample_meshes" / "registry" / "fandisk.off"
    out = []
    v, f = synthetic.bumpy_sphere(6, subdivisions=6)
    out.append(("6 bumps, noise 0.1 e", (analysis.add_normal_noise(v, f, 0.1, seed=2), f)))
    if fandisk.is_file():
        import pymeshlab

        ms = pymeshlab.MeshSet()
        ms.load_new_mesh(str(fandisk))
        v, f = synthetic.remeshed(ms.current_mesh().vertex_matrix(), ms.current_mesh().face_matrix(), 0.8)
        out.append(("fandisk remeshed, noise 0.2 e", (analysis.add_normal_noise(v, f, 0.2, seed=1), f)))
    v, f = synthetic.torus(40, 400)
    out.append(("torus, 10:1 triangles", (v, f)))
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "images" / "robust_before_after.png")
    ap.add_argument("--size", type=int, default=420)
    args = ap.parse_args()
    rows = []
    for title, mesh in cases():
        pair = []
        for label, params in (("before", BEFORE), ("now", {})):
            r = meshlab_featreg.extract(mesh, **params)
            c = r.counts()
            caption = (
                f"{title}, {label}: {c['convex']['regions']}/{c['concave']['regions']} regions, "
                f"{len(r.curves['convex'])}/{len(r.curves['concave'])} ridges/ravines"
            )
            im = r.image(size=args.size)
            canvas = Image.new("RGB", (im.width, im.height + 22), "white")
            canvas.paste(im, (0, 22))
            ImageDraw.Draw(canvas).text((6, 4), caption, fill=(0, 0, 0))
            pair.append(canvas)
            print(caption, flush=True)
        rows.append(pair)
    w = sum(p.width for p in rows[0])
    h = sum(max(p.height for p in row) for row in rows)
    sheet = Image.new("RGB", (w, h), "white")
    y = 0
    for row in rows:
        x = 0
        for p in row:
            sheet.paste(p, (x, y))
            x += p.width
        y += max(p.height for p in row)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    sheet.save(args.out)
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
