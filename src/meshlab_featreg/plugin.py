"""Finding the compiled MeshLab plugin and loading it into pymeshlab."""

from __future__ import annotations

import os
from pathlib import Path

from .names import FILTERS

PLUGIN_FILE = "libfilter_featreg.so"
#: Environment variable that points at a plugin file to load instead of the packaged one.
PLUGIN_ENV = "MESHLAB_FEATREG_PLUGIN"


_loaded: Path | None = None


class PluginNotFoundError(RuntimeError):
    """The compiled plugin is not where meshlab_featreg looks for it."""


def plugin_path() -> Path:
    """Path of the plugin file that :func:`load` would load.

    ``$MESHLAB_FEATREG_PLUGIN`` wins; otherwise the copy installed inside this package by
    ``pip install .``. Raises :class:`PluginNotFoundError` with build instructions when missing.
    """
    env = os.environ.get(PLUGIN_ENV)
    if env:
        p = Path(env)
        if not p.is_file():
            raise PluginNotFoundError(f"{PLUGIN_ENV}={env} does not name an existing plugin file")
        return p.resolve()
    p = Path(__file__).resolve().parent / "lib" / PLUGIN_FILE
    if p.is_file():
        return p
    raise PluginNotFoundError(
        f"the meshlab-featreg plugin is not built: {p} is missing. Build and install it with "
        "'pip install .' in the meshlab-featreg source folder (or 'make setup'), or set "
        f"{PLUGIN_ENV} to a built {PLUGIN_FILE}."
    )


def _bind(name: str):
    """The filter ``name`` as a method, as pymeshlab binds its own (``pymeshlab.bind_function``),
    with a docstring."""
    import pymeshlab

    method = pymeshlab.bind_function(name)
    method.__doc__ = f"Apply the meshlab-featreg filter '{name}' (see pymeshlab.print_filter_parameter_list)."
    return method


def load() -> Path:
    """Load the plugin into pymeshlab once and bind its filters as ``pymeshlab.MeshSet`` methods.

    Safe to call any number of times; returns the path of the loaded plugin. After it, each
    filter of :data:`FILTERS` runs as ``ms.<name>(...)`` as well as ``ms.apply_filter(name, ...)``.
    """
    global _loaded
    import pymeshlab

    if _loaded is None:
        path = plugin_path()
        if not set(FILTERS) <= set(pymeshlab.filter_list()):
            pymeshlab.load_plugin(str(path))
        _loaded = path
    for name in FILTERS:
        if not hasattr(pymeshlab.MeshSet, name):
            setattr(pymeshlab.MeshSet, name, _bind(name))
    return _loaded
