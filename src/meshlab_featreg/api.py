"""The Python API in one namespace, as earlier releases had it: :func:`extract` and
:class:`FeatureResult` with the helpers around them. The code lives in modules by
responsibility: :mod:`~meshlab_featreg.pipeline` (extract), :mod:`~meshlab_featreg.result`
(FeatureResult, read_result), :mod:`~meshlab_featreg.parameters` (defaults and checks),
:mod:`~meshlab_featreg.layers` (reading the layers the filters add) and
:mod:`~meshlab_featreg.names` (the filters' names)."""

from __future__ import annotations

from .layers import (
    NO_CURVE_STATS,
    NO_RAW_STATS,
    NO_SMOOTH_STATS,
    Boundary,
    CurveResult,
    CutMesh,
    RawResult,
    SmoothResult,
    boundary_polylines,
    feature_curves,
    raw_feature_regions,
    smooth_feature_regions,
)
from .names import (
    CURVE_NAMES,
    KIND_CODES,
    KINDS,
    STAGE1,
    STAGE2,
    STAGE3,
    STAGE4,
    STAGES,
)
from .parameters import (
    CONTROLLED,
    ENUMS,
    filter_defaults,
    parameter_names,
    parameter_stage,
    resolve_parameters,
    stage_parameters,
)
from .pipeline import MeshInput, extract, load_mesh_file, recover_after_failure
from .result import (
    BOTH_COLOR,
    BOUNDARY_COLORS,
    CURVE_COLORS,
    REGION_COLORS,
    SURFACE,
    FeatureResult,
    KindResult,
    read_result,
)

__all__ = [
    "BOTH_COLOR",
    "BOUNDARY_COLORS",
    "CONTROLLED",
    "CURVE_COLORS",
    "CURVE_NAMES",
    "ENUMS",
    "KINDS",
    "KIND_CODES",
    "NO_CURVE_STATS",
    "NO_RAW_STATS",
    "NO_SMOOTH_STATS",
    "REGION_COLORS",
    "STAGE1",
    "STAGE2",
    "STAGE3",
    "STAGE4",
    "STAGES",
    "SURFACE",
    "Boundary",
    "CurveResult",
    "CutMesh",
    "FeatureResult",
    "KindResult",
    "MeshInput",
    "RawResult",
    "SmoothResult",
    "boundary_polylines",
    "extract",
    "feature_curves",
    "filter_defaults",
    "load_mesh_file",
    "parameter_names",
    "parameter_stage",
    "raw_feature_regions",
    "read_result",
    "recover_after_failure",
    "resolve_parameters",
    "smooth_feature_regions",
    "stage_parameters",
]
