"""Write the shipped filter scripts src/meshlab_featreg/scripts/*.mlx (see
src/meshlab_featreg/filter_scripts.py) by applying each chain through pymeshlab to a sample mesh
with convex and concave features and saving the MeshSet's filter history, so that every
parameter is written the way MeshLab itself writes it.

Run from the repository with the package installed (``make setup``):
    .venv/bin/python scripts/make_filter_scripts.py
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "sample_meshes"))

import pymeshlab  # noqa: E402

import meshlab_featreg  # noqa: E402
import synthetic  # noqa: E402
from meshlab_featreg.filter_scripts import SHIPPED_SCRIPTS, chain_steps  # noqa: E402


def write_script(path: Path, preset: str) -> None:
    """Apply the chain of ``preset`` to an extruded cross (convex creases on its rims, concave
    ones at its reflex corners) and save the filter history as ``path``."""
    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(*synthetic.extruded_polygon("cross", cell=16)))
    for name, params in chain_steps(preset):
        ms.apply_filter(name, **params)
    ms.save_filter_script(str(path))


def main() -> int:
    meshlab_featreg.load()
    out = ROOT / "src" / "meshlab_featreg" / "scripts"
    out.mkdir(exist_ok=True)
    for file, preset in SHIPPED_SCRIPTS.items():
        write_script(out / file, preset)
        print(out / file)
    return 0


if __name__ == "__main__":
    sys.exit(main())
