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

:func:`check_script` checks the values of this suite's filters in any script before it runs.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from xml.parsers import expat

from .names import FILTER_OF_MENU_TEXT, STAGE_FILTERS
from .presets import PARAMETER_STAGE, PRESET_ORDER, preset_parameters

SCRIPT_DIR = Path(__file__).resolve().parent / "scripts"

#: Shipped script file name -> the preset whose Table 2 row it holds.
SHIPPED_SCRIPTS = {
    "default_chain.mlx": "buddha_head",
    **{f"preset_{name}.mlx": name for name in PRESET_ORDER if name != "buddha_head"},
}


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


# ------------------------------------------------------------------------ checking a script


class ScriptError(ValueError):
    """A filter script that cannot be replayed as written: ``<file>:<line>: <what>``."""


@dataclass
class ScriptFilter:
    """One ``<filter>`` element of a script: its name (MeshLab's menu text), its line, and its
    parameters: the attributes of each ``<Param>`` (``name``, ``value``, ``type``...), with the
    element's line under ``"__line__"``."""

    name: str
    line: int
    params: list[dict[str, str]]


def read_script(path: str | Path) -> list[ScriptFilter]:
    """The filters of a MeshLab filter script in order, with the line of each element
    (ScriptError for a file that is not a filter script)."""
    path = Path(path)
    filters: list[ScriptFilter] = []
    depth = 0
    parser = expat.ParserCreate()

    def start(tag: str, attrs: dict[str, str]) -> None:
        nonlocal depth
        depth += 1
        line = parser.CurrentLineNumber
        if depth == 1 and tag != "FilterScript":
            raise ScriptError(
                f"{path}:{line}: not a MeshLab filter script (its root element is <{tag}>, "
                "not <FilterScript>)"
            )
        if depth == 2 and tag in ("filter", "xmlfilter"):
            filters.append(ScriptFilter(attrs.get("name", ""), line, []))
        elif depth == 3 and tag in ("Param", "xmlparam") and filters:
            filters[-1].params.append({**attrs, "__line__": str(line)})

    def end(tag: str) -> None:
        nonlocal depth
        depth -= 1

    parser.StartElementHandler, parser.EndElementHandler = start, end
    try:
        parser.Parse(path.read_bytes(), True)
    except expat.ExpatError as e:
        raise ScriptError(
            f"{path}:{e.lineno}: not a MeshLab filter script: {expat.errors.messages[e.code]}"
        ) from None
    except OSError as e:
        raise ScriptError(f"{path}: cannot be read: {e.strerror}") from None
    if not filters:
        raise ScriptError(f"{path}: holds no filter")
    return filters


def _parse_value(text: str, default: bool | int | float, attrs: Mapping[str, str]) -> str | None:
    """Why ``text`` is not a valid value for a parameter whose default is ``default`` (None if
    it is)."""
    if isinstance(default, bool):
        return None if text in ("true", "false") else "must be true or false"
    if isinstance(default, int):
        try:
            value = int(text)
        except ValueError:
            return "must be an integer"
        cardinality = attrs.get("enum_cardinality")
        if cardinality is not None and cardinality.isdigit() and not 0 <= value < int(cardinality):
            return f"must be one of 0 to {int(cardinality) - 1} (an enumeration)"
        return None
    try:
        number = float(text)
    except ValueError:
        return "must be a number (with a point as the decimal separator)"
    return None if math.isfinite(number) else "must be a finite number"


def check_script(path: str | Path) -> list[ScriptFilter]:
    """Check every parameter of every filter of this suite in the script ``path`` against the
    plugin's parameter list: a known name, a value present and readable as its type (true/false,
    an integer, an enumeration's index, a finite number with a point). pymeshlab and MeshLab
    replace such a value silently by the default; this raises ``ScriptError`` naming the file,
    the line, the filter and the parameter. Other filters (MeshLab's own) are left to MeshLab.
    Ranges are checked by the plugin when the filter runs (its message starts with the
    parameter's name). Returns the script's filters."""
    from .parameters import filter_defaults

    defaults = filter_defaults()
    filters = read_script(path)
    for f in filters:
        name = FILTER_OF_MENU_TEXT.get(f.name)
        if name is None:
            continue
        for attrs in f.params:
            where = f"{path}:{attrs['__line__']}: filter {f.name!r}"
            param = attrs.get("name")
            if not param:
                raise ScriptError(f"{where}: a parameter without a name")
            if param not in defaults[name]:
                raise ScriptError(
                    f"{where}: unknown parameter {param!r}; its parameters are {', '.join(defaults[name])}"
                )
            if "value" not in attrs:
                raise ScriptError(f"{where}: parameter {param!r} has no value")
            problem = _parse_value(attrs["value"], defaults[name][param], attrs)
            if problem:
                raise ScriptError(f"{where}: parameter {param!r} {problem}, got {attrs['value']!r}")
    return filters
