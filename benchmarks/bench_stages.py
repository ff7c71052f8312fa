#!/usr/bin/env python3
"""Benchmark of the meshlab-featreg stages against MeshLab's own discrete curvature filter.

For each target size (about 35K, 67K, 250K and 1M vertices, made by Loop-subdividing pymeshlab's
bunny sample, the last step restricted to the longest edges so that the size is hit within a few
percent), times each stage and ``compute_scalar_by_discrete_curvature_per_vertex`` on the same
mesh in the same process, and prints both times and their ratio (the targets in the issues are
ratios: stage 1 at the default scale at most 0.5x, the whole pipeline, both kinds, at most 1.2x;
``cut_mesh`` adds at most 0.3x to stage 3). Times are the median of ``--repeat`` runs, through
pymeshlab's ``apply_filter`` for both sides; the runs of a stage and of the curvature filter (on its
own copy of the mesh, so that it does not overwrite the quality the stages pass on) alternate, so
that the ratio of each row is measured over the same stretch of time (on a shared machine the
speed of both moves by tens of percent over a minute).

The rows, numbered as ``--stages`` takes them: 1 stage 1, 2 stage 2, 3 stage 3 with
``cut_mesh`` (on the same raw regions as row 4, which it leaves selected), 4 stage 3, 5 stage 4,
6 the all-stages filter; after the table, what ``cut_mesh`` adds to stage 3 (rows 3 and 4).

The last row per size is the all-stages filter ``compute_feature_regions_and_curves`` (stages 1-4
for convex and concave features). After the table, its growth between sizes (time ratio against
vertex ratio) and, as a reference, the paper's Table 1 totals (Pentium IV 3.06 GHz): 9.891 s for
the 35,378-vertex Buddha head and 15.399 s for the 67,173-vertex Venus, one kind per run.

    python benchmarks/bench_stages.py [--sizes 35000,67000,250000,1000000] [--stages 1,2,3,4,5,6]
                                      [--repeat 5] [--json F]

``--stages`` times only the given stages; the earlier stages they read from still run once, untimed.
``--noise S`` adds Gaussian noise of S mean edge lengths along the normals (seed 1) to each mesh
first, as a scan has it: from about 0.15 stage 1's automatic denoising runs, and its cost shows
(the targets are for the meshes as made, without noise).
"""

from __future__ import annotations

import argparse
import itertools
import json
import statistics
import sys
import time
from pathlib import Path

import pymeshlab

import meshlab_featreg
from meshlab_featreg import analysis

BASE = Path(pymeshlab.__file__).parent / "tests" / "sample_meshes" / "bunny.obj"
CACHE = Path(__file__).resolve().parent / ".cache"
REFERENCE = "compute_scalar_by_discrete_curvature_per_vertex"

# name -> (filter, parameters), run in this order on the same mesh: each stage reads what the
# previous one wrote; an entry in KEEPS_INPUT leaves the selection as it found it, so that the
# next one runs on the same input.
STAGES = {
    "stage 1 feature weights": ("compute_scalar_feature_weights_by_hinge_angle", {}),
    "stage 2 raw regions": ("compute_selection_raw_feature_regions", {}),
    "stage 3 with cut_mesh": ("compute_selection_smooth_feature_regions", {"cut_mesh": True}),
    "stage 3 smooth regions": ("compute_selection_smooth_feature_regions", {}),
    "stage 4 feature curves": ("generate_feature_curves_by_skeleton", {}),
    "pipeline, both kinds": ("compute_feature_regions_and_curves", {}),
}
PIPELINE = "pipeline, both kinds"
KEEPS_INPUT = {"stage 3 with cut_mesh"}
CUT, SMOOTH = "stage 3 with cut_mesh", "stage 3 smooth regions"
# The paper's Table 1: vertices -> total seconds of its four steps (one feature kind).
PAPER_TOTALS = {35_378: 0.851 + 2.105 + 3.795 + 3.140, 67_173: 1.732 + 3.914 + 5.215 + 4.538}


def loop(ms: pymeshlab.MeshSet, threshold: float) -> None:
    ms.meshing_surface_subdivision_loop(iterations=1, threshold=pymeshlab.PercentageValue(threshold))


def make_mesh(target: int) -> Path:
    """A Loop-subdivided bunny with ``target`` vertices (within 3%), cached as PLY."""
    CACHE.mkdir(exist_ok=True)
    path = CACHE / f"bunny_{target}.ply"
    if path.is_file():
        return path
    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(str(BASE))
    while ms.current_mesh().vertex_number() * 4 <= target:
        loop(ms, 0.0)
    base = ms.current_mesh()
    if base.vertex_number() < 0.97 * target:
        # One more Loop step on the edges longer than a threshold (percent of the bbox diagonal),
        # found by bisection so that the vertex count lands near the target.
        lo, hi = 0.0, 5.0
        for _ in range(30):
            mid = (lo + hi) / 2
            trial = pymeshlab.MeshSet()
            trial.add_mesh(base)
            loop(trial, mid)
            n = trial.current_mesh().vertex_number()
            if abs(n - target) <= 0.03 * target:
                ms = trial
                break
            lo, hi = (lo, mid) if n < target else (mid, hi)
        else:
            sys.exit(f"could not make a mesh of about {target} vertices")
    ms.save_current_mesh(str(path), save_vertex_quality=False, save_vertex_color=False)
    return path


def timed(
    ms: pymeshlab.MeshSet,
    name: str,
    params: dict,
    repeat: int,
    reference: pymeshlab.MeshSet,
    keep_input: bool = False,
) -> tuple[float, float]:
    """Median times of `repeat` runs of the filter and of REFERENCE on `reference`, alternating.
    Each run of the filter is on the state the previous stages left: the selection is saved and
    restored around each run (stage 3 rewrites the selection it reads), and after the last one too
    with `keep_input`; the layers a run adds are deleted."""
    times, reference_times = [], []
    source = ms.current_mesh_id()
    selection = ms.current_mesh().vertex_selection_array().copy()
    for _ in range(repeat):
        t0 = time.perf_counter()
        reference.apply_filter(REFERENCE)
        reference_times.append(time.perf_counter() - t0)
        restore_selection(ms, selection)
        t0 = time.perf_counter()
        ms.apply_filter(name, **params)
        times.append(time.perf_counter() - t0)
        for layer in range(source + 1, source + 64):
            if ms.mesh_id_exists(layer):
                ms.set_current_mesh(layer)
                ms.delete_current_mesh()
        ms.set_current_mesh(source)
    if keep_input:
        restore_selection(ms, selection)
    return statistics.median(times), statistics.median(reference_times)


def restore_selection(ms: pymeshlab.MeshSet, selection) -> None:
    """Puts back a vertex selection (through a temporary attribute and MeshLab's own filter)."""
    if not selection.any():
        return
    name = f"bench_selection_{next(_ATTRIBUTE_NAMES)}"  # pymeshlab cannot remove attributes
    ms.current_mesh().add_vertex_custom_scalar_attribute(selection.astype(float), name)
    ms.compute_selection_by_condition_per_vertex(condselect=f"{name} > 0.5")


_ATTRIBUTE_NAMES = itertools.count()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument(
        "--sizes", default="35000,67000,250000,1000000", help="comma-separated target vertex counts"
    )
    ap.add_argument("--repeat", type=int, default=5, help="runs per measurement (median is kept)")
    ap.add_argument(
        "--stages",
        default=",".join(str(i + 1) for i in range(len(STAGES))),
        help="comma-separated stage numbers to time (earlier stages run once, untimed)",
    )
    ap.add_argument("--json", type=Path, help="also write the results to this JSON file")
    ap.add_argument(
        "--noise", type=float, default=0.0, help="normal noise added first, in mean edge lengths (default 0)"
    )
    args = ap.parse_args()
    if not args.noise >= 0:
        ap.error("--noise: a noise level of at least 0")
    wanted = {int(s) for s in args.stages.split(",")}
    if not wanted <= set(range(1, len(STAGES) + 1)):
        ap.error(f"--stages: numbers from 1 to {len(STAGES)}")
    meshlab_featreg.load()

    rows = []
    print(f"{'vertices':>9}  {'stage':<26} {'stage s':>9} {'curvature s':>12} {'ratio':>7}")
    for target in (int(s) for s in args.sizes.split(",")):
        ms = pymeshlab.MeshSet()
        ms.load_new_mesh(str(make_mesh(target)))
        if args.noise > 0:
            V, F = ms.current_mesh().vertex_matrix(), ms.current_mesh().face_matrix()
            ms = pymeshlab.MeshSet()
            ms.add_mesh(pymeshlab.Mesh(analysis.add_normal_noise(V, F, args.noise, seed=1), F), "noisy")
        nv = ms.current_mesh().vertex_number()
        reference = pymeshlab.MeshSet()
        reference.add_mesh(ms.current_mesh(), "reference")  # a copy
        reference.apply_filter(REFERENCE)  # a first run, untimed, as the stages' earlier ones
        for number, (stage, (name, params)) in enumerate(STAGES.items(), start=1):
            if number > max(wanted):
                break
            if number not in wanted:  # only to give the later stages their input
                if stage not in KEEPS_INPUT:
                    ms.apply_filter(name, **params)
                continue
            t, ref = timed(ms, name, params, args.repeat, reference, keep_input=stage in KEEPS_INPUT)
            rows.append(
                dict(
                    vertices=nv,
                    stage=stage,
                    seconds=t,
                    curvature_seconds=ref,
                    ratio=t / ref,
                    noise=args.noise,
                )
            )
            print(f"{nv:>9}  {stage:<26} {t:>9.4f} {ref:>12.4f} {t / ref:>6.3f}x", flush=True)
    for nv in sorted({r["vertices"] for r in rows}):
        at = {r["stage"]: r for r in rows if r["vertices"] == nv}
        if CUT in at and SMOOTH in at:
            extra = (at[CUT]["seconds"] - at[SMOOTH]["seconds"]) / at[SMOOTH]["curvature_seconds"]
            print(f"cut_mesh adds {extra:.3f}x discrete curvature to stage 3 at {nv} vertices")
    pipeline = [r for r in rows if r["stage"] == PIPELINE]
    for a, b in zip(pipeline, pipeline[1:]):
        print(
            f"pipeline growth {a['vertices']} -> {b['vertices']} vertices: "
            f"{b['vertices'] / a['vertices']:.2f}x vertices, {b['seconds'] / a['seconds']:.2f}x time"
        )
    for nv, total in PAPER_TOTALS.items():
        print(f"paper's Table 1: {nv} vertices, {total:.3f} s for one kind (Pentium IV)")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
