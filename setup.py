"""Build hook of meshlab-featreg (the metadata is in pyproject.toml).

``pip install .`` compiles the double-precision MeshLab plugin (the variant that pymeshlab 2025.7
loads) with CMake and Ninja and ships it inside the ``meshlab_featreg`` package. The MeshLab
2025.07 headers come from ``scripts/fetch_meshlab_headers.py`` (``MESHLAB_SRC`` overrides it).
"""
from __future__ import annotations

import importlib.util
import os
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py
from setuptools.dist import Distribution

ROOT = Path(__file__).resolve().parent
PLUGIN = "libfilter_featreg.so"


def pymeshlab_common_lib() -> Path:
    spec = importlib.util.find_spec("pymeshlab")
    if spec is None or not spec.submodule_search_locations:
        sys.exit("meshlab-featreg: pymeshlab 2025.7 must be installed to build the plugin "
                 "(pip install pymeshlab==2025.7.post1)")
    lib = Path(list(spec.submodule_search_locations)[0]) / "lib" / "libmeshlab-common.so"
    if not lib.is_file():
        sys.exit(f"meshlab-featreg: {lib} is missing: is this pymeshlab 2025.7 for Linux?")
    return lib


def build_plugin(build_dir: Path) -> Path:
    """Configure and build the double variant of the plugin; return the built file."""
    for tool in ("cmake", "ninja"):
        if shutil.which(tool) is None:
            sys.exit(f"meshlab-featreg: '{tool}' is missing: run 'make setup' as root, or install "
                     "the packages listed by scripts/install_system_deps.sh")
    src = subprocess.run([sys.executable, str(ROOT / "scripts" / "fetch_meshlab_headers.py")],
                         check=True, stdout=subprocess.PIPE, text=True).stdout.strip()
    subprocess.run(["cmake", "-S", str(ROOT / "filters"), "-B", str(build_dir), "-G", "Ninja",
                    "-DCMAKE_BUILD_TYPE=Release", "-DFEATREG_PRECISION=double",
                    f"-DMESHLAB_SRC={src}", f"-DMESHLAB_COMMON_LIB={pymeshlab_common_lib()}"],
                   check=True, stdout=subprocess.DEVNULL)
    subprocess.run(["cmake", "--build", str(build_dir), "--target", "filter_featreg"], check=True)
    return build_dir / PLUGIN


class BuildPyWithPlugin(build_py):
    def run(self) -> None:
        super().run()
        build_dir = Path(os.environ.get("FEATREG_BUILD_DIR", ROOT / "build" / "pip"))
        plugin = build_plugin(build_dir)
        dest = Path(self.build_lib) / "meshlab_featreg" / "lib"
        dest.mkdir(parents=True, exist_ok=True)
        shutil.copy2(plugin, dest / PLUGIN)


class BinaryDistribution(Distribution):
    """The wheel carries a compiled plugin: tag it for this platform, not as pure Python."""

    def has_ext_modules(self) -> bool:
        return True


# The project's metadata is in pyproject.toml; this file only adds the CMake build of the plugin.
setup(
    cmdclass={"build_py": BuildPyWithPlugin},
    distclass=BinaryDistribution,
)
