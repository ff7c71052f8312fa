"""The stage filters' parameters as extract() takes them: their defaults, read from the plugin,
the checks of a value given from Python, the presets applied, the kinds."""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

import numpy as np

from .names import FILTERS, KIND_CODES, STAGES
from .presets import PRESET_ORDER, preset_parameters

if TYPE_CHECKING:
    pass


#: Parameters that :func:`extract` sets itself (``feature_kind`` comes from ``kinds``).
CONTROLLED = ("feature_kind",)


#: Enumerated parameters and their values.
ENUMS = {
    "normalization": {
        0: "radians (Eq. 1 as printed)",
        1: "robust scale, clamped to [-1, 1]",
        2: "typical bending, tanh to [0, 1)",
    }
}


_defaults: dict[str, dict[str, bool | int | float]] | None = None


def _clean(value: Any) -> bool | int | float:
    """A parameter value as a plain int or float; pymeshlab reports floats as float32, so
    0.4 comes back as 0.4000000059604645: keep 7 significant digits."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, numbers.Integral):
        return int(value)
    return float(f"{float(value):.7g}")


def filter_defaults() -> dict[str, dict[str, bool | int | float]]:
    """Every filter's parameters (:data:`names.FILTERS`) and their default values, read from the
    plugin (loaded if needed): ``{filter name: {parameter: default}}``."""
    global _defaults
    if _defaults is None:
        import pymeshlab

        from .plugin import load

        load()
        ms = pymeshlab.MeshSet()  # defaults may depend on the mesh: none of ours do
        ms.add_mesh(pymeshlab.Mesh(np.eye(3), np.array([[0, 1, 2]])))
        _defaults = {
            name: {p: _clean(v) for p, v in ms.filter_parameter_values(name).items()} for name in FILTERS
        }
    return {name: dict(values) for name, values in _defaults.items()}


def stage_parameters() -> dict[str, dict[str, int | float]]:
    """Each stage filter's parameters and their default values, read from the plugin (loaded
    if needed): ``{filter name: {parameter: default}}`` in pipeline order, without the
    parameters :func:`extract` sets itself (:data:`CONTROLLED`)."""
    defaults = filter_defaults()
    return {name: {p: v for p, v in defaults[name].items() if p not in CONTROLLED} for _, name in STAGES}


def parameter_names() -> list[str]:
    """The names :func:`extract` accepts as keyword parameters, in pipeline order."""
    return [p for values in stage_parameters().values() for p in values]


def parameter_stage(name: str) -> str:
    """The stage filter that takes the parameter ``name``."""
    for stage, values in stage_parameters().items():
        if name in values:
            return stage
    raise _unknown_parameter(name)


def _unknown_parameter(name: str) -> ValueError:
    if name in CONTROLLED:
        return ValueError(f"{name}: set by the 'kinds' argument, not as a parameter")
    return ValueError(f"{name}: unknown parameter; valid parameters: {', '.join(parameter_names())}")


def _check_value(name: str, value: Any, default: int | float) -> int | float:
    if isinstance(default, bool):  # a switch: True/False, or 1/0 as a script or command line has it
        if isinstance(value, (bool, np.bool_)) or (isinstance(value, numbers.Integral) and value in (0, 1)):
            return bool(value)
        raise TypeError(f"{name} must be True or False, got {value!r}")
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a number, got {value!r}")
    if not math.isfinite(float(value)):
        raise ValueError(f"{name} must be finite, got {value!r}")
    if isinstance(default, int):
        if float(value) != int(value):
            raise ValueError(f"{name} must be an integer, got {value!r}")
        value = int(value)
        if not -(2**31) <= value < 2**31:  # the filters' integers are 32 bits
            raise ValueError(f"{name} must be between {-(2**31)} and {2**31 - 1}, got {value!r}")
        if name in ENUMS and value not in ENUMS[name]:
            choices = ", ".join(f"{k} ({v})" for k, v in ENUMS[name].items())
            raise ValueError(f"{name} must be one of {choices}, got {value!r}")
        return value
    return float(value)


def resolve_parameters(preset: str | None = None, **params: Any) -> dict[str, int | float]:
    """Every stage parameter's value for :func:`extract`: the filters' defaults, replaced by the
    preset's seven Table 2 values (if ``preset`` is given), replaced by ``params``. Raises
    ``ValueError`` naming an unknown parameter (and listing the valid ones), a value that is
    not a finite number (or not an integer where one is needed), or an unknown preset."""
    defaults = {p: v for values in stage_parameters().values() for p, v in values.items()}
    resolved = dict(defaults)
    if preset is not None:
        if not isinstance(preset, str):
            raise ValueError(f"preset must be a string, got {preset!r}")
        if preset.strip().lower() != "custom":
            resolved.update(preset_parameters(preset))
    for name, value in params.items():
        if name not in defaults:
            raise _unknown_parameter(name)
        resolved[name] = _check_value(name, value, defaults[name])
    return resolved


def _preset_key(preset: str | None) -> str | None:
    if preset is None or preset.strip().lower() == "custom":
        return None
    key = preset.strip().lower().replace(" ", "_").replace("-", "_")
    return key if key in PRESET_ORDER else None


def _check_kinds(kinds: str | Iterable[str]) -> tuple[str, ...]:
    if isinstance(kinds, str):
        items = [k.strip() for k in kinds.split(",")]
    else:
        try:
            items = list(kinds)
        except TypeError:
            raise ValueError(f"kinds must be 'convex', 'concave' or both, got {kinds!r}") from None
    out: list[str] = []
    for k in items:
        if not isinstance(k, str) or k.strip().lower() not in KIND_CODES:
            raise ValueError(f"kinds: {k!r} is not a feature kind; choose from convex, concave")
        k = k.strip().lower()
        if k in out:
            raise ValueError(f"kinds: {k!r} is given twice")
        out.append(k)
    if not out:
        raise ValueError("kinds must name at least one feature kind (convex, concave)")
    return tuple(out)
