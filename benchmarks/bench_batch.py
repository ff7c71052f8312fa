#!/usr/bin/env python3
"""Benchmark of ``meshlab-featreg batch``: meshes per minute in local mode (1 and 2 worker
processes) and on a Dask cluster of 1 and of 2 workers on this machine (a real ``dask
scheduler`` and ``dask worker`` processes on 127.0.0.1, as in tests/test_batch_cluster.py), and
the cluster's overhead per mesh against local mode with as many workers.

The meshes are copies of a Loop-subdivided bunny of each ``--sizes`` vertex count (as
benchmarks/bench_stages.py makes them, cached in benchmarks/.cache), ``--meshes`` per size. Each
configuration runs :func:`meshlab_featreg.batch` on all of them into a fresh folder; the time
is the call's wall time, the fastest of ``--repeat`` rounds (each round runs every
configuration once, so that load from other programs hits them alike). Local mode starts its
worker processes in every call (that is part of its cost); the cluster's workers are started
once and warmed up
with one small batch first (an existing cluster's workers have imported pymeshlab already).

A "local Dask cluster" row is what local mode would cost if it ran on Dask: a
``distributed.LocalCluster`` started and stopped inside the timed call.

``extra s per mesh`` = wall time x workers / meshes - the mean of the tasks' own seconds: what
a mesh costs beyond its extraction (process start-up, scheduling, result transfer, waiting for
the last mesh); ``extra / task``: that as a fraction of the task's time, the per-mesh overhead
(the target for the cluster: at most 10% on meshes of 50K vertices and up). ``time vs local`` =
the configuration's wall time / local mode's - 1 with as many workers; on a machine whose cores
other programs also use, the tasks' own times vary from round to round and this ratio with
them, while ``extra / task`` stays comparable.

    python benchmarks/bench_batch.py [--sizes 50000,100000] [--meshes 8] [--repeat 3]
                                     [--png] [--json F]
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

import meshlab_featreg

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "tests"))
from bench_stages import make_mesh  # noqa: E402

from dask_cluster import DaskCluster  # noqa: E402


def copies(mesh: Path, n: int, folder: Path) -> list[Path]:
    """``n`` copies of ``mesh`` under different names (each is a task of its own)."""
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for i in range(n):
        path = folder / f"{mesh.stem}_{i:03d}{mesh.suffix}"
        shutil.copyfile(mesh, path)
        paths.append(path)
    return paths


def one_batch(
    meshes: list[Path], work: Path, png: bool, call=meshlab_featreg.batch, **kw
) -> tuple[float, list[float]]:
    """Wall time of one batch into a fresh folder, and the tasks' own seconds."""
    out = work / f"out-{time.monotonic_ns()}"
    t0 = time.perf_counter()
    outcomes = call(meshes, out, png=png, **kw)
    wall = time.perf_counter() - t0
    failed = [o for o in outcomes if o.error]
    if failed:
        sys.exit(f"{failed[0].mesh}: {failed[0].error}")
    shutil.rmtree(out)
    return wall, [o.row["seconds"] for o in outcomes]


def local_dask_batch(meshes: list[Path], out: Path, png: bool, workers: int) -> list:
    """What local mode would cost on Dask: a LocalCluster started and stopped by the call."""
    from distributed import LocalCluster

    with LocalCluster(
        n_workers=workers, threads_per_worker=1, processes=True, dashboard_address="127.0.0.1:0"
    ) as cluster:
        return meshlab_featreg.batch(meshes, out, scheduler=cluster.scheduler_address, png=png)


CONFIGS = [
    ("local", 1),
    ("local", 2),
    ("local Dask cluster", 1),
    ("local Dask cluster", 2),
    ("cluster", 1),
    ("cluster", 2),
]


def run_size(size: int, n: int, args: argparse.Namespace, work: Path) -> list[dict]:
    """Every configuration on ``n`` meshes of ``size`` vertices, ``repeat`` rounds, each round
    running them one after the other (so that load from elsewhere hits all alike); the fastest
    round of each."""
    meshes = copies(make_mesh(size), n, work / f"in-{size}")
    times: dict[tuple[str, int], list] = {c: [] for c in CONFIGS}
    with DaskCluster(1, logs=work / "logs1") as one, DaskCluster(2, logs=work / "logs2") as two:
        clusters = {1: one.address, 2: two.address}
        for workers, address in clusters.items():  # warm: the workers import pymeshlab
            warm = copies(meshes[0], workers, work / f"warm-{workers}")
            meshlab_featreg.batch(warm, work / f"warm-out-{workers}", scheduler=address)
        for _ in range(args.repeat):
            for mode, workers in CONFIGS:
                if mode == "local":
                    kw = {"jobs": workers}
                elif mode == "cluster":
                    kw = {"scheduler": clusters[workers]}
                else:
                    kw = {"call": local_dask_batch, "workers": workers}
                times[mode, workers].append(one_batch(meshes, work, args.png, **kw))
    rows = []
    for (mode, workers), runs in times.items():
        wall, tasks = min(runs, key=lambda r: r[0])
        rows.append(
            {"vertices": size, "mode": mode, "workers": workers, "wall": wall, "task": statistics.mean(tasks)}
        )
    for row in rows:
        row["meshes_per_minute"] = 60 * n / row["wall"]
        local = next(r for r in rows if r["mode"] == "local" and r["workers"] == row["workers"])
        row["overhead"] = row["wall"] / local["wall"] - 1
        # Worker-seconds per mesh beyond the task's own: start-up, scheduling, waiting.
        row["per_mesh_extra"] = row["wall"] * row["workers"] / n - row["task"]
    return rows


def print_table(rows: list[dict], n: int) -> None:
    print(f"\n{n} meshes per size; wall time of the whole batch call (fastest round)\n")
    print(
        "| vertices | mode | workers | seconds | meshes/min | mean task s | extra s per mesh "
        "| extra / task | time vs local |"
    )
    print("|---:|---|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        overhead = "-" if r["mode"] == "local" else f"{100 * r['overhead']:+.1f}%"
        print(
            f"| {r['vertices']:,} | {r['mode']} | {r['workers']} | {r['wall']:.2f} | "
            f"{r['meshes_per_minute']:.1f} | {r['task']:.2f} | {r['per_mesh_extra']:.2f} | "
            f"{100 * r['per_mesh_extra'] / r['task']:.0f}% | {overhead} |"
        )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--sizes", default="50000,100000", help="vertex counts, comma-separated (default 50000,100000)"
    )
    parser.add_argument("--meshes", type=int, default=8, help="meshes per size (default 8)")
    parser.add_argument(
        "--repeat", type=int, default=3, help="rounds of all configurations (default 3); the fastest counts"
    )
    parser.add_argument("--png", action="store_true", help="also render each mesh's picture")
    parser.add_argument("--json", type=Path, help="also write the rows as JSON")
    args = parser.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]
    rows = []
    with tempfile.TemporaryDirectory(prefix="bench-batch-") as tmp:
        for size in sizes:
            rows += run_size(size, args.meshes, args, Path(tmp))
            print(f"{size} vertices done", file=sys.stderr)
    print_table(rows, args.meshes)
    if args.json:
        args.json.write_text(json.dumps(rows, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
