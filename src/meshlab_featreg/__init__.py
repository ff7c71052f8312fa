"""meshlab-featreg: smooth feature regions and feature curves of triangle meshes, as MeshLab filters.

Importing this package has no side effect on pymeshlab. Call :func:`load` to load the plugin
into pymeshlab and bind its filters as ``pymeshlab.MeshSet`` methods::

    import pymeshlab, meshlab_featreg
    meshlab_featreg.load()
    ms = pymeshlab.MeshSet()
    ms.load_new_mesh("lion-head.off")
    ms.compute_scalar_feature_weights_by_hinge_angle(feature_kind=0)
    weights = ms.current_mesh().vertex_scalar_array()

or run the whole pipeline (both kinds, four stages) in one call and get numpy arrays::

    result = meshlab_featreg.extract("lion-head.off", preset="venus")
    result.regions["convex"], result.curves["concave"]  # or result.by_kind["convex"].regions
    result.save("out/lion-head")
    result.render("out/lion-head.png")

(:func:`extract` loads the plugin itself.) :func:`batch` runs it on many meshes, in local
worker processes or on a Dask cluster.
"""

from .cli.batch import BatchOutcome, batch
from .parameters import parameter_names
from .pipeline import extract
from .plugin import FILTERS, PLUGIN_ENV, PluginNotFoundError, load, plugin_path
from .presets import PRESET_ORDER, PRESETS
from .result import FeatureResult, KindResult, read_result

__all__ = [
    "FILTERS",
    "PLUGIN_ENV",
    "PRESETS",
    "PRESET_ORDER",
    "BatchOutcome",
    "FeatureResult",
    "KindResult",
    "PluginNotFoundError",
    "batch",
    "extract",
    "load",
    "parameter_names",
    "plugin_path",
    "read_result",
]
__version__ = "0.1.0"
