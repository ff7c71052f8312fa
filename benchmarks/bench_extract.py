#!/usr/bin/env python3
"""Benchmark of ``meshlab_featreg.extract()`` against the filters it runs and MeshLab's own
discrete curvature filter, and of its peak memory against the loaded mesh's.

For each size (a Loop-subdivided bunny, as ``bench_stages.py`` makes it), in the same process:
the median time of ``compute_scalar_by_discrete_curvature_per_vertex``, of ``extract(path)``
(both kinds, default parameters), of the filters inside it (the sum of
``FeatureResult.timings``) and of the same work done with pymeshlab directly (``load_new_mesh``
of the file into a new MeshSet, the all-stages filter, and the MeshSet freed): ``x direct`` is
what ``extract()`` costs beyond pymeshlab's own calls. Then, each in a fresh process, the peak resident memory
after loading the mesh into pymeshlab and after ``extract(path)``. The targets (field report):
``extract()`` at most 1.15x its filters and 1.2x discrete curvature; peak memory at most 2x the
loaded mesh's.

    python benchmarks/bench_extract.py [--sizes 250000,655000] [--repeat 3]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

import pymeshlab

import meshlab_featreg
from meshlab_featreg.names import ALL_STAGES

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_stages import REFERENCE, make_mesh  # noqa: E402

# VmHWM, not ru_maxrss: Linux carries ru_maxrss over from the forking (large) parent.
PEAK = """
import sys, meshlab_featreg, pymeshlab
if sys.argv[2] == "load":
    ms = pymeshlab.MeshSet(); ms.load_new_mesh(sys.argv[1])
else:
    meshlab_featreg.extract(sys.argv[1])
print(next(l.split()[1] for l in open("/proc/self/status") if l.startswith("VmHWM:")))
"""


def peak_kib(path: Path, what: str) -> int:
    """Peak resident memory (KiB) of a fresh process that loads or extracts ``path``."""
    out = subprocess.run(
        [sys.executable, "-c", PEAK, str(path), what], check=True, capture_output=True, text=True
    ).stdout
    return int(out.split()[-1])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", default="250000,655000", help="comma-separated target vertex counts")
    ap.add_argument("--repeat", type=int, default=3, help="runs per measurement (median is kept)")
    args = ap.parse_args()
    meshlab_featreg.load()
    print(
        f"{'vertices':>9} {'curvature s':>12} {'extract s':>10} {'filters s':>10} {'direct s':>9} "
        f"{'x filters':>10} {'x curvature':>12} {'x direct':>9} {'peak load MiB':>14} "
        f"{'peak extract MiB':>17} {'x mem':>6}"
    )
    for target in (int(s) for s in args.sizes.split(",")):
        path = make_mesh(target)
        ms = pymeshlab.MeshSet()
        ms.load_new_mesh(str(path))
        nv = ms.current_mesh().vertex_number()
        curvature, total, filters, direct = [], [], [], []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            ms.apply_filter(REFERENCE)
            curvature.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            r = meshlab_featreg.extract(path)
            total.append(time.perf_counter() - t0)
            filters.append(sum(r.timings.values()))
            t0 = time.perf_counter()
            by_hand = pymeshlab.MeshSet()
            by_hand.load_new_mesh(str(path))
            by_hand.apply_filter(ALL_STAGES)
            del by_hand  # as extract() frees its own MeshSet before it returns
            direct.append(time.perf_counter() - t0)
        c, t, f, d = (statistics.median(x) for x in (curvature, total, filters, direct))
        load_kib, extract_kib = peak_kib(path, "load"), peak_kib(path, "extract")
        print(
            f"{nv:>9} {c:>12.3f} {t:>10.3f} {f:>10.3f} {d:>9.3f} "
            f"{t / f:>9.2f}x {t / c:>11.2f}x {t / d:>8.2f}x {load_kib / 1024:>14.0f} "
            f"{extract_kib / 1024:>17.0f} {extract_kib / load_kib:>5.2f}x",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
