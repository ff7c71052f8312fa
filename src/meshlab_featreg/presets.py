"""The parameter presets of the paper's Table 2.

Each preset gives the seven parameters of Table 2 under the names the filters use:
``threshold`` (T, Eq. 8), ``lambda1`` and ``lambda2`` (Eq. 9), ``nu`` (Eq. 9), ``dt`` (Eq. 12) for
stage 2, ``alpha`` (Eq. 14) for stage 3 and ``omega`` (Eq. 20) for stage 4. The all-stages filter
``compute_feature_regions_and_curves`` holds the same table (its ``preset`` parameter takes the
index in :data:`PRESET_ORDER`, and the last index is "custom"); a test checks that both agree.
"""

from __future__ import annotations

from .names import STAGE2, STAGE3, STAGE4

#: Which stage's filter takes each Table 2 parameter.
PARAMETER_STAGE = {
    "threshold": STAGE2,
    "lambda1": STAGE2,
    "lambda2": STAGE2,
    "nu": STAGE2,
    "dt": STAGE2,
    "alpha": STAGE3,
    "omega": STAGE4,
}

#: Table 2 of the paper, one row per model.
PRESETS: dict[str, dict[str, float]] = {
    "buddha_head": {
        "threshold": 0.4,
        "lambda1": 1.0,
        "lambda2": 1.0,
        "nu": 2.0,
        "dt": 0.1,
        "alpha": 0.2,
        "omega": 0.9,
    },
    "venus": {
        "threshold": 0.6,
        "lambda1": 1.0,
        "lambda2": 1.0,
        "nu": 4.5,
        "dt": 0.1,
        "alpha": 0.25,
        "omega": 0.9,
    },
    "female": {
        "threshold": 0.4,
        "lambda1": 1.0,
        "lambda2": 1.0,
        "nu": 2.0,
        "dt": 0.1,
        "alpha": 0.15,
        "omega": 0.9,
    },
    "male": {
        "threshold": 0.4,
        "lambda1": 1.0,
        "lambda2": 1.0,
        "nu": 2.0,
        "dt": 0.1,
        "alpha": 0.15,
        "omega": 0.9,
    },
}

#: Order of the all-stages filter's ``preset`` choice; index len(PRESET_ORDER) is "custom".
PRESET_ORDER = ("buddha_head", "venus", "female", "male")

#: What each preset is for (the paper's model it was tuned on).
PRESET_DESCRIPTIONS = {
    "buddha_head": "the paper's defaults (Buddha face, 35K vertices): few large regions on a "
    "smooth statue; a good first try on any scan",
    "venus": "Venus (67K vertices): a higher threshold T and a larger region term nu keep only "
    "the strongest features of a finely detailed surface; slightly smoother boundaries",
    "female": "Female head (50K vertices): the Buddha values with a smaller alpha, boundaries "
    "closer to the raw regions for many small features",
    "male": "Male head (45K vertices): as Female",
}


def preset_parameters(name: str) -> dict[str, float]:
    """A copy of the Table 2 row ``name`` (one of :data:`PRESET_ORDER`, case-insensitive, spaces
    or hyphens allowed: "Buddha head" works). Raises ``ValueError`` naming the choices."""
    key = name.strip().lower().replace(" ", "_").replace("-", "_")
    if key not in PRESETS:
        raise ValueError(f"preset must be one of {', '.join(PRESET_ORDER)} (got {name!r})")
    return dict(PRESETS[key])
