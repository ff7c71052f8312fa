"""Write the shipped filter scripts src/meshlab_featreg/scripts/*.mlx (see
src/meshlab_featreg/filter_scripts.py) by applying each chain through pymeshlab to a sample mesh
with convex and concave features and saving the MeshSet's filter history, so that every
parameter is written the way MeshLab itself writes it.

Run from the repository with the package installed (``make setup``):
    .venv/bin/python scripts/make_filter_scripts.py
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "sample_meshes"))

import pymeshlab  # noqa: E402

import meshlab_featreg  # noqa: E402
import synthetic  # noqa: E402
from meshlab_featreg.filter_scripts import SHIPPED_SCRIPTS, chain_steps  # noqa: E402

#: The order of a parameter's attributes in the shipped scripts. MeshLab writes them in the order
#: of a hash table, which changes from run to run; a fixed order keeps the files stable under
#: regeneration (and the tests' edits of them, which look for ``name=... value=...``).
ATTRIBUTE_ORDER = ("name", "enum_cardinality", "value", "description", "tooltip", "type")


def canonical_attributes(text: str) -> str:
    """``text`` with the attributes of every ``<Param .../>`` element in ATTRIBUTE_ORDER, then
    the others (the enum's labels) by name."""

    def reorder(m: re.Match) -> str:
        attributes = dict(re.findall(r'(\w+)="([^"]*)"', m.group(1)))
        rank = {a: i for i, a in enumerate(ATTRIBUTE_ORDER)}
        names = sorted(attributes, key=lambda a: (rank.get(a, len(rank)), a))
        return "<Param " + " ".join(f'{a}="{attributes[a]}"' for a in names) + "/>"

    return re.sub(r'<Param((?:\s+\w+="[^"]*")*)\s*/>', reorder, text)


def write_script(path: Path, preset: str) -> None:
    """Apply the chain of ``preset`` to an extruded cross (convex creases on its rims, concave
    ones at its reflex corners) and save the filter history as ``path``."""
    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(*synthetic.extruded_polygon("cross", cell=16)))
    for name, params in chain_steps(preset):
        ms.apply_filter(name, **params)
    ms.save_filter_script(str(path))
    path.write_text(canonical_attributes(path.read_text()))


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
