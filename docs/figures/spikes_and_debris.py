"""Pictures of a scan's outliers (docs/images/spikes_and_debris.png): bunny00 clean, with 40 spikes
of 6 mean edge lengths measured as they are (``ignore_spikes=False``) and with the default, and
with 30 floating blobs of 12 vertices, whose bending no longer sets the weights' unit.

    .venv/bin/python docs/figures/spikes_and_debris.py [--out docs/images/spikes_and_debris.png]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import meshlab_featreg
from meshlab_featreg.render import render_grid

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "sample_meshes"))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import load_registry_mesh  # noqa: E402

import synthetic  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "images" / "spikes_and_debris.png")
    ap.add_argument("--size", type=int, default=420)
    args = ap.parse_args()
    ms = load_registry_mesh("bunny00")
    v, f = ms.current_mesh().vertex_matrix(), ms.current_mesh().face_matrix()
    w, _ = synthetic.with_spikes(v, f, 40, 6.0)
    cases = [
        ("bunny00, clean", (v, f), {}),
        ("40 spikes of 6 e, measured as they are", (w, f), {"ignore_spikes": False}),
        ("40 spikes of 6 e, ignore_spikes (default)", (w, f), {}),
        ("30 floating blobs of 12 vertices (default)", synthetic.with_blobs(v, f, 30), {}),
    ]
    pictures, labels = [], []
    for title, mesh, params in cases:
        r = meshlab_featreg.extract(mesh, **params)
        c = r.counts()
        label = (
            f"{title}\n{c['convex']['regions']} / {c['concave']['regions']} regions, "
            f"{len(r.curves['convex'])} / {len(r.curves['concave'])} ridges / ravines"
        )
        pictures.append(r.image(size=args.size))
        labels.append(label)
        print(label.replace("\n", ": "), flush=True)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    print(render_grid(args.out, pictures, columns=2, labels=labels, font_size=16))
    return 0


if __name__ == "__main__":
    sys.exit(main())
