"""The MeshLab filter scripts (``.mlx``) shipped in the package.

Each script is the chain of the four stage filters for convex features and then for concave ones
(stage 1, 2, 3, 4 with ``feature_kind`` convex, then the same with concave), with the seven Table 2
parameters of one preset (:mod:`meshlab_featreg.presets`) and the defaults for the others. They
run unchanged in MeshLab desktop (Filters > Show current filter script > Open, then Apply Script)
and in pymeshlab (``MeshSet.load_filter_script`` then ``apply_filter_script``), and give the same
regions and curves as the all-stages filter ``compute_feature_regions_and_curves`` with that
preset. As scripts they stop at the first stage that has nothing to work on: on a mesh without any
concave edge, the concave stage 2 refuses constant weights; the all-stages filter skips that kind.

``default_chain.mlx`` holds the defaults (the Buddha head row); ``preset_<name>.mlx`` the others.
The files are written by ``scripts/make_filter_scripts.py`` in the source tree.
"""
from __future__ import annotations

from pathlib import Path

from .presets import PARAMETER_STAGE, PRESET_ORDER, preset_parameters

SCRIPT_DIR = Path(__file__).resolve().parent / "scripts"

STAGE_FILTERS = (
    "compute_scalar_feature_weights_by_hinge_angle",
    "compute_selection_raw_feature_regions",
    "compute_selection_smooth_feature_regions",
    "generate_feature_curves_by_skeleton",
)

#: Shipped script file name -> the preset whose Table 2 row it holds.
SHIPPED_SCRIPTS = {"default_chain.mlx": "buddha_head",
                   **{f"preset_{name}.mlx": name for name in PRESET_ORDER if name != "buddha_head"}}


def chain_steps(preset: str = "buddha_head") -> list[tuple[str, dict[str, float | int]]]:
    """The filter calls of a shipped script, as ``(pymeshlab filter name, parameters)``: the four
    stages for convex features, then for concave ones, with the Table 2 row ``preset``."""
    row = preset_parameters(preset)
    steps: list[tuple[str, dict[str, float | int]]] = []
    for kind in (0, 1):
        for name in STAGE_FILTERS:
            params: dict[str, float | int] = {p: v for p, v in row.items() if PARAMETER_STAGE[p] == name}
            if name == STAGE_FILTERS[0]:
                params["feature_kind"] = kind
            steps.append((name, params))
    return steps


def shipped_script(name: str) -> Path:
    """Path of the shipped script ``name`` (a key of :data:`SHIPPED_SCRIPTS`, with or without
    ``.mlx``); ``ValueError`` naming the choices otherwise."""
    file = name if name.endswith(".mlx") else f"{name}.mlx"
    if file not in SHIPPED_SCRIPTS:
        raise ValueError(f"no shipped script {name!r}; the scripts are {', '.join(SHIPPED_SCRIPTS)}")
    path = SCRIPT_DIR / file
    if not path.is_file():  # pymeshlab's load_filter_script only prints a warning for a missing file
        raise FileNotFoundError(f"{path} is missing: reinstall meshlab-featreg (pip install .)")
    return path
