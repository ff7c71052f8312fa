#!/usr/bin/env python3
"""Robustness of the default pipeline on noisy and irregular meshes with known answers.

Runs ``meshlab_featreg.extract`` with default parameters (or ``--param name=value``) on:

- **creases**: CAD-like shapes whose creases are known: extruded orthogonal polygons and the
  registry's CAD parts (fandisk, rotor, couplingdown, anchor_dense), remeshed isotropically by
  MeshLab, with noise of 0, 0.1, 0.2 and 0.3 mean edge lengths (e) along the unit normals. The
  ground truth is the creases of the coarse model that turn at least 45 degrees
  (``--truth-degrees``). Ridges are judged against convex creases and ravines against concave
  ones: precision (share of curve
  length within 2 e of a crease; 1 e on clean meshes), recall (share of crease length within that
  of a curve) and the curves' median offset from the crease. The same is measured for MeshLab's
  own ``compute_selection_crease_per_edge`` at its default 45 degrees, each kind on its own.
- **modelled**: the extruded polygons, three primitives as CAD programs tessellate them (a
  cylinder of 64 facets, a cone fanned from its apex, long facets under a fine dome) and the
  registry's CAD parts as modelled (their own triangulation, long thin triangles and faces
  without inner vertices included), noise-free: the same measures within 1 e (the primitives:
  within 1% of the diagonal).
- **bumps**: spheres with k Gaussian bumps, noise up to 0.2 e: counts of regions and curves.
- **tori**: a smooth torus in five triangulations (regular grid, 10:1 thin triangles, random
  edge flips, isotropic remesh, a coarse grid of 64 x 24): counts (no region and no curve is
  right).
- **organic**: the registry's organic meshes: the share of curves shorter than 5 e, the smallest
  region; with noise of 0.3 e, the selected area against the clean mesh's and their IoU
  (``--organic-noise 0.1,0.2,0.3`` adds other levels, under ``by_noise``).
- **triangulation**: one surface in two triangulations or at two resolutions (registry meshes
  and their quadric decimations too, and the same meshes with half of their faces split in four,
  with the default ball and with one ``radius`` for both): IoU of the regions of each kind.
- **outliers**: a raw scan's outliers on bunny00 and lion-head (spikes of one vertex of 3 and 6 e,
  spikes of three vertices of 4 e, floating blobs of 12 vertices; sample_meshes/synthetic.py):
  regions and curves, the regions' IoU with the clean scan's, the spikes found and the vertices
  left out of the unit.

    python benchmarks/robustness.py [--groups creases,modelled,bumps,tori,organic,triangulation,outliers]
                                    [--param scale=4] [--json out.json] [--quick]
                                    [--truth-degrees 45] [--organic-noise 0.3]

Prints one table per group and the targets of the issue "Robust features on real scans" next to
the measured values. The registry meshes come from ``make meshes`` (sample_meshes/registry);
groups that need them are skipped with a note when they are missing.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pymeshlab

import meshlab_featreg
from meshlab_featreg import analysis

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "sample_meshes"))
import synthetic  # noqa: E402

REGISTRY = ROOT / "sample_meshes" / "registry"
CAD_PARTS = ("fandisk", "rotor", "couplingdown", "anchor_dense")
ORGANIC = ("lion-head", "mannequin-devil", "man", "bunny00", "head")
NOISE = (0.0, 0.1, 0.2, 0.3)
CURVE_OF = {"convex": "ridges", "concave": "ravines"}


def load(path: Path) -> tuple[np.ndarray, np.ndarray]:
    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(str(path.resolve()))
    m = ms.current_mesh()
    return np.array(m.vertex_matrix()), np.array(m.face_matrix())


def meshlab_creases(V: np.ndarray, F: np.ndarray, kind: str) -> list[np.ndarray]:
    """MeshLab's crease selection at its default 45 degrees, one kind (the other side's limit
    moved out of reach), as two-point polylines."""
    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(V, F))
    limits = (
        {"angledegpos": 45.0, "angledegneg": -181.0}
        if kind == "convex"
        else {"angledegpos": 181.0, "angledegneg": -45.0}
    )
    ms.compute_selection_crease_per_edge(**limits)
    ms.generate_polyline_from_selected_edges()
    layer = ms.current_mesh()
    if layer.edge_number() == 0:
        return []
    P, E = layer.vertex_matrix(), layer.edge_matrix()
    return [P[e] for e in E]


def crease_cases(quick: bool) -> Iterator[tuple[str, np.ndarray, np.ndarray, dict[str, np.ndarray]]]:
    """(name, coarse V, coarse F, remesh target in % of the diagonal) of the crease shapes."""
    for name in ("L", "cross") if quick else tuple(synthetic.POLYGONS):
        v, f = synthetic.extruded_polygon(name, cell=1, height=1)
        yield f"extruded {name}", v, f, 1.2
    for name in () if quick else CAD_PARTS:
        path = REGISTRY / f"{name}.off"
        if path.is_file():
            v, f = load(path)
            yield name, v, f, 0.8


ONLY = ""  # --only: a substring of the case names to run
CANDIDATE = "plugin"  # --candidate: "plugin" (stage 1 as built) or "bilateral" (see bilateral_weights)
TRUTH_DEGREES = 45.0  # --truth-degrees: the smallest turn of a crease of the ground truth
ORGANIC_NOISE: tuple[float, ...] = (0.3,)  # --organic-noise: the noise levels of the organic group


def bilateral_weights(
    V: np.ndarray, F: np.ndarray, iterations: int = 10, sigma_r: float = 0.35
) -> dict[str, np.ndarray]:
    """The other candidate for stage 1 at a scale: bilateral filtering of the face normals (Zheng
    et al., "Bilateral normal filtering for mesh denoising", 2011, its local iterative scheme over
    the faces that share a vertex, spatial sigma the mean distance of adjacent face centroids),
    then Eq. 1 on the hinge angles between filtered normals, normalised as stage 1's default
    (tanh of the bending over 4 x the median, within [1.6, 2.4] rad)."""
    from scipy import sparse

    V, F = np.asarray(V, dtype=float), np.asarray(F, dtype=np.int64)
    incidence = sparse.csr_matrix(
        (np.ones(F.size), (np.repeat(np.arange(len(F)), 3), F.ravel())), shape=(len(F), len(V))
    )
    ff = (incidence @ incidence.T).tocoo()
    i, j = ff.row, ff.col
    raw = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    area = 0.5 * np.linalg.norm(raw, axis=1)
    n = raw / (2 * area[:, None])
    c = V[F].mean(axis=1)
    d = np.linalg.norm(c[i] - c[j], axis=1)
    sigma_s = d[i != j].mean()
    ws = area[j] * np.exp(-(d**2) / (2 * sigma_s**2))
    for _ in range(iterations):
        wr = np.exp(-np.sum((n[i] - n[j]) ** 2, axis=1) / (2 * sigma_r**2))
        acc = np.zeros_like(n)
        np.add.at(acc, i, (ws * wr)[:, None] * n[j])
        n = acc / np.linalg.norm(acc, axis=1, keepdims=True)
    E, f0, f1 = analysis.edges_of(F)
    x = np.cross(n[f0], n[f1])
    sign = np.sign(np.einsum("ij,ij->i", x, V[E[:, 1]] - V[E[:, 0]]))
    angle = np.arctan2(np.linalg.norm(x, axis=1) * sign, np.einsum("ij,ij->i", n[f0], n[f1]))
    convex, concave = np.zeros(len(V)), np.zeros(len(V))
    for k in range(2):
        np.maximum.at(convex, E[:, k], angle)
        np.maximum.at(concave, E[:, k], -angle)
    unit = np.clip(4 * np.median(np.maximum(convex, concave)), 1.6, 2.4)
    return {"convex": np.tanh(convex / unit), "concave": np.tanh(concave / unit)}


class CandidateResult:
    """What the benchmark reads of a run of stages 2-4 on given weights (as of a FeatureResult)."""

    kinds = ("convex", "concave")

    def __init__(self, regions: dict[str, np.ndarray], curves: dict[str, list[np.ndarray]]):
        self.regions, self.curves = regions, curves

    def counts(self) -> dict[str, dict[str, int]]:
        return {k: {"regions": int(self.regions[k].max() + 1)} for k in self.kinds}


def stages_on_weights(
    V: np.ndarray, F: np.ndarray, weights: dict[str, np.ndarray], params: dict[str, Any]
) -> CandidateResult:
    """Stages 2-4 (the filters, with their defaults and ``params``) on given weights."""
    from meshlab_featreg import api

    meshlab_featreg.load()
    regions, curves = {}, {}
    for kind, u in weights.items():
        ms = pymeshlab.MeshSet()
        ms.add_mesh(pymeshlab.Mesh(V, F, v_scalar_array=u))
        ms.apply_filter(
            api.STAGE2, **{k: v for k, v in params.items() if api.parameter_stage(k) == api.STAGE2}
        )
        regions[kind], curves[kind] = np.full(len(V), -1), []
        if ms.current_mesh().vertex_selection_array().any():
            regions[kind] = api.smooth_feature_regions(ms).region
            curves[kind] = [b.points for b in api.feature_curves(ms).curves]
    return CandidateResult(regions, curves)


def run(V: np.ndarray, F: np.ndarray, params: dict[str, Any]):
    """The pipeline with stage 1 of the plugin, or of the --candidate."""
    if CANDIDATE == "bilateral":
        return stages_on_weights(V, F, bilateral_weights(V, F), params)
    return meshlab_featreg.extract((V, F), **params)


def crease_row(
    name: str,
    noise: float,
    V: np.ndarray,
    F: np.ndarray,
    e: float,
    truth: dict[str, np.ndarray],
    params: dict[str, Any],
) -> dict[str, Any]:
    """The crease measures of one mesh (V, F) against the creases ``truth`` of its model: within
    1 e when noise-free, 2 e otherwise (e: the mean edge length of the noise-free mesh)."""
    r = run(V, F, params)
    tol = (1.0 if noise == 0 else 2.0) * e
    row: dict[str, Any] = {"case": name, "noise": noise, "vertices": len(V), "tolerance_e": tol / e}
    for kind in ("convex", "concave"):
        if len(truth[kind]) == 0:
            continue
        p, rc = analysis.precision_recall(r.curves[kind], truth[kind], tol, e / 4)
        mp, mr = analysis.precision_recall(meshlab_creases(V, F, kind), truth[kind], tol, e / 4)
        row[kind] = {
            "precision": p,
            "recall": rc,
            "curves": len(r.curves[kind]),
            "offset_e": analysis.median_offset(r.curves[kind], truth[kind], e / 4) / e,
            "meshlab_precision": mp,
            "meshlab_recall": mr,
        }
    print(format_crease_row(row), flush=True)
    return row


def run_creases(params: dict[str, Any], quick: bool) -> list[dict[str, Any]]:
    rows = []
    for name, v, f, target in crease_cases(quick):
        if ONLY not in name:
            continue
        truth = analysis.crease_segments(v, f, TRUTH_DEGREES)
        V0, F0 = synthetic.remeshed(v, f, target)
        e = analysis.mean_edge_length(V0, F0)
        for noise in NOISE:
            V = analysis.add_normal_noise(V0, F0, noise, seed=1)
            rows.append(crease_row(name, noise, V, F0, e, truth, params))
    return rows


def run_modelled(params: dict[str, Any], quick: bool) -> list[dict[str, Any]]:
    rows = []
    # The extruded polygons as modelled: two triangles per face of the voxels' outline, every
    # vertex on a crease (a coarse CAD tessellation).
    for name in ("L",) if quick else tuple(synthetic.POLYGONS):
        if ONLY in f"extruded {name}":
            v, f = synthetic.extruded_polygon(name, cell=1, height=1)
            e, truth = analysis.mean_edge_length(v, f), analysis.crease_segments(v, f, TRUTH_DEGREES)
            rows.append(crease_row(f"extruded {name} (modelled)", 0.0, v, f, e, truth, params))
    # Primitives as CAD programs tessellate them: a cylinder of 64 long facets, a cone fanned from
    # its apex and its base's centre, long facets under a finely tessellated dome. Their mean edge
    # lengths are a tenth of the part or more, so the tolerance is in hundredths of the diagonal.
    primitives = {
        "cylinder 64": synthetic.faceted_cylinder(64, height=2.0),
        "cone 48": synthetic.faceted_cone(48),
        "domed cylinder": synthetic.domed_cylinder(),
    }
    for name, (v, f) in () if quick else primitives.items():
        if ONLY in name:
            e, truth = (
                0.01 * float(np.linalg.norm(np.ptp(v, axis=0))),
                analysis.crease_segments(v, f, TRUTH_DEGREES),
            )
            rows.append(crease_row(f"{name} (modelled)", 0.0, v, f, e, truth, params))
    for name in CAD_PARTS[:2] if quick else CAD_PARTS + ("blade", "fandisk_large"):
        path = REGISTRY / f"{name}.off"
        if ONLY not in name or not path.is_file():
            continue
        v, f = load(path)
        e, truth = analysis.mean_edge_length(v, f), analysis.crease_segments(v, f, TRUTH_DEGREES)
        rows.append(crease_row(f"{name} (modelled)", 0.0, v, f, e, truth, params))
    return rows


def format_crease_row(row: dict[str, Any]) -> str:
    out = f"{row['case']:18s} noise {row['noise']:.1f}  "
    for kind in ("convex", "concave"):
        if kind in row:
            k = row[kind]
            out += (
                f"{CURVE_OF[kind]}: P {k['precision']:.3f} R {k['recall']:.3f} off {k['offset_e']:.2f}e "
                f"n {k['curves']:3d} (MeshLab P {k['meshlab_precision']:.3f} R {k['meshlab_recall']:.3f})  "
            )
    return out


def counts(r: meshlab_featreg.FeatureResult) -> dict[str, int]:
    c = r.counts()
    return {
        "convex_regions": c["convex"]["regions"],
        "concave_regions": c["concave"]["regions"],
        "ridges": len(r.curves["convex"]),
        "ravines": len(r.curves["concave"]),
    }


def run_bumps(params: dict[str, Any], quick: bool) -> list[dict[str, Any]]:
    rows = []
    for k in (3, 6) if quick else (3, 6, 10):
        v, f = synthetic.bumpy_sphere(k, subdivisions=6)
        for noise in (0.0, 0.1, 0.2):
            r = run(analysis.add_normal_noise(v, f, noise, seed=2), f, params)
            row = {"k": k, "noise": noise, **counts(r)}
            row["ok"] = (
                row["convex_regions"] == k
                and abs(row["concave_regions"] - k) <= 1
                and row["ridges"] <= k
                and row["ravines"] <= k + 1
            )
            rows.append(row)
            print(f"bumps k={k:2d} noise {noise:.1f}: {row}", flush=True)
    return rows


def tori() -> Iterator[tuple[str, np.ndarray, np.ndarray]]:
    v, f = synthetic.torus(120, 40)
    yield "regular", v, f
    yield "thin 10:1", *synthetic.torus(40, 400)
    yield "random flips", *synthetic.random_flips(v, f, 0.3)
    yield "isotropic", *synthetic.remeshed(*synthetic.torus(240, 80), 1.5)
    # Coarse: the ball spans a good part of the tube, which then bends about 1 rad across it.
    yield "coarse 64 x 24", *synthetic.torus(64, 24, minor=0.3)


def run_tori(params: dict[str, Any], quick: bool) -> list[dict[str, Any]]:
    rows = []
    for name, v, f in tori():
        row = {"triangulation": name, "vertices": len(v), **counts(run(v, f, params))}
        rows.append(row)
        print(f"torus {name:14s}: {row}", flush=True)
    return rows


def run_organic(params: dict[str, Any], quick: bool) -> list[dict[str, Any]]:
    rows = []
    for name in ORGANIC[:2] if quick else ORGANIC:
        path = REGISTRY / f"{name}.off"
        if not path.is_file():
            print(f"organic {name}: skipped, {path} is missing (make meshes)")
            continue
        v, f = load(path)
        e = analysis.mean_edge_length(v, f)
        area = analysis.vertex_areas(v, f)
        clean = run(v, f, params)
        noisy = {
            level: run(analysis.add_normal_noise(v, f, level, seed=3), f, params)
            for level in sorted({0.3, *ORGANIC_NOISE})
        }
        lengths = [
            float(np.linalg.norm(np.diff(c, axis=0), axis=1).sum()) / e
            for kind in clean.kinds
            for c in clean.curves[kind]
        ]
        sizes = [
            int(np.sum(clean.regions[kind] == i))
            for kind in clean.kinds
            for i in range(int(clean.regions[kind].max()) + 1)
        ]
        row: dict[str, Any] = {
            "mesh": name,
            "vertices": len(v),
            "curves": len(lengths),
            "short_curve_share": float(np.mean(np.array(lengths) < 5)) if lengths else 0.0,
            "smallest_region": min(sizes) if sizes else None,
        }
        for kind in clean.kinds:
            a = clean.regions[kind] >= 0

            def against_clean(r: meshlab_featreg.FeatureResult) -> tuple[float | None, float]:
                b = r.regions[kind] >= 0
                union = area[a | b].sum()
                ratio = float(area[b].sum() / area[a].sum()) if a.any() else None
                return ratio, float(area[a & b].sum() / union) if union > 0 else 1.0

            ratio, iou = against_clean(noisy[0.3])
            row[kind] = {
                "selected_share": float(area[a].sum() / area.sum()),
                "noisy_area_ratio": ratio,
                "noisy_iou": iou,
            }
            if ORGANIC_NOISE != (0.3,):
                row[kind]["by_noise"] = {
                    level: dict(zip(("area_ratio", "iou"), against_clean(noisy[level])))
                    for level in ORGANIC_NOISE
                }
        rows.append(row)
        print(f"organic {name:16s}: {row}", flush=True)
    return rows


def run_triangulation(params: dict[str, Any], quick: bool) -> list[dict[str, Any]]:
    pairs = []
    v, f = synthetic.bumpy_sphere(6, subdivisions=6)
    pairs.append(("bumpy sphere: icosphere / isotropic", (v, f), synthetic.remeshed(v, f, 1.2)))
    pairs.append(("bumpy sphere: icosphere / random flips", (v, f), synthetic.random_flips(v, f, 0.3)))
    pairs.append(
        ("bumpy sphere: 40,962 / 10,242 vertices", (v, f), synthetic.bumpy_sphere(6, subdivisions=5))
    )
    cv, cf = synthetic.extruded_polygon("cross", cell=1, height=1)
    pairs.append(
        (
            "extruded cross: two isotropic remeshes",
            synthetic.remeshed(cv, cf, 1.2),
            synthetic.remeshed(cv, cf, 0.9),
        )
    )
    # A registry mesh and its decimation to half its faces, and the same mesh with half of it
    # tessellated twice as finely (the surface unchanged), each with the default ball (scale x each
    # mesh's own mean edge length) and with one radius for both (the original's).
    shared: dict[str, dict[str, Any]] = {}
    for mesh in ("lion-head", "man") if not quick else ("lion-head",):
        path = REGISTRY / f"{mesh}.off"
        if path.is_file():
            lv, lf = load(path)
            for other, made in (
                ("decimated to 50%", synthetic.decimated(lv, lf, 0.5)),
                ("half refined", synthetic.half_refined(lv, lf)),
            ):
                pairs.append((f"{mesh}: original / {other}", (lv, lf), made))
                name = f"{mesh}: original / {other}, one radius"
                pairs.append((name, (lv, lf), made))
                shared[name] = {"radius": 2.5 * analysis.mean_edge_length(lv, lf)}
    rows = []
    for name, (v1, f1), (v2, f2) in pairs:
        pair_params = {**params, **shared.get(name, {})}
        r1 = run(v1, f1, pair_params)
        r2 = run(v2, f2, pair_params)
        row: dict[str, Any] = {"pair": name}
        for kind in ("convex", "concave"):
            a, b = r1.regions[kind] >= 0, r2.regions[kind] >= 0
            if a.any() or b.any():
                row[kind] = analysis.transferred_iou(v1, f1, a, v2, f2, b)
        rows.append(row)
        print(f"triangulation {row}", flush=True)
    return rows


def run_outliers(params: dict[str, Any], quick: bool) -> list[dict[str, Any]]:
    """A raw scan's outliers on bunny00 (lion-head too unless quick): spikes of one vertex (3 and
    6 e), of three (4 e), floating blobs of 12 vertices and holes of 40 faces, against the clean
    scan: regions and curves per kind, the regions' IoU with the clean ones (on the scan's own
    vertices, those left by the holes), the spikes found and the vertices left out of the unit."""
    rows = []
    for name in ("bunny00",) if quick else ("bunny00", "lion-head"):
        path = REGISTRY / f"{name}.off"
        if not path.is_file():
            print(f"outliers {name}: skipped, {path} is missing (make meshes)")
            continue
        v, f = load(path)
        clean = run(v, f, params)
        # (case, mesh, the scan's vertex of each vertex of the mesh where some went, else None)
        holes = synthetic.with_holes(v, f, 20)
        spikes_of_three = synthetic.with_spikes(v, f, 20, 4.0, seed=4, size=3)[0]
        cases = [
            ("clean", (v, f), None),
            ("40 spikes of 3 e", (synthetic.with_spikes(v, f, 40, 3.0)[0], f), None),
            ("40 spikes of 6 e", (synthetic.with_spikes(v, f, 40, 6.0)[0], f), None),
            ("20 spikes of 3 vertices, 4 e", (spikes_of_three, f), None),
            ("30 blobs of 12 vertices", synthetic.with_blobs(v, f, 30), None),
            ("20 holes of 40 faces", holes[:2], holes[2]),
        ]
        for case, (w, g), at in cases:
            r = run(w, g, params)
            weights = r.stats["convex"]["weights"]
            row: dict[str, Any] = {
                "mesh": name,
                "case": case,
                "spikes": weights.get("spike_vertices"),
                "left_out": weights.get("unit_left_out_vertices"),
            }
            for kind in ("convex", "concave"):
                a = clean.regions[kind] >= 0 if at is None else clean.regions[kind][at] >= 0
                b = r.regions[kind][: len(v)] >= 0
                row[kind] = {
                    "regions": r.counts()[kind]["regions"],
                    "curves": len(r.curves[kind]),
                    "iou": float((a & b).sum() / (a | b).sum()) if (a | b).any() else 1.0,
                }
            rows.append(row)
            print(f"outliers {name:10s} {case:30s}: {row}", flush=True)
    return rows


GROUPS = {
    "creases": run_creases,
    "modelled": run_modelled,
    "bumps": run_bumps,
    "tori": run_tori,
    "organic": run_organic,
    "triangulation": run_triangulation,
    "outliers": run_outliers,
}


def parse_params(items: list[str]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for item in items:
        name, _, value = item.partition("=")
        try:
            out[name] = float(value) if any(c in value for c in ".e") else int(value)
        except ValueError:  # a word: refine=off
            out[name] = value
    return out


def main() -> int:
    global ONLY, CANDIDATE, TRUTH_DEGREES, ORGANIC_NOISE
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--groups", default=",".join(GROUPS))
    ap.add_argument("--param", action="append", default=[], help="name=value for extract()")
    ap.add_argument("--quick", action="store_true", help="fewer shapes (a smoke run)")
    ap.add_argument("--only", default="", help="only the cases whose name contains this")
    ap.add_argument(
        "--candidate",
        choices=("plugin", "bilateral"),
        default="plugin",
        help="stage 1 of the plugin, or bilateral normal filtering (bilateral_weights)",
    )
    ap.add_argument(
        "--truth-degrees",
        type=float,
        default=TRUTH_DEGREES,
        help="the smallest turn of a ground-truth crease (the issue's 45; e.g. 20 also counts the "
        "gentler creases of couplingdown; MeshLab's crease selection stays at its 45)",
    )
    ap.add_argument(
        "--organic-noise",
        default="0.3",
        help="comma-separated noise levels (in e) of the organic group, each against the clean mesh "
        "(the issue's target is at 0.3; the others are reported under by_noise)",
    )
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    params = parse_params(args.param)
    ONLY, CANDIDATE, TRUTH_DEGREES = args.only, args.candidate, args.truth_degrees
    ORGANIC_NOISE = tuple(float(x) for x in args.organic_noise.split(","))
    results: dict[str, Any] = {"params": params}
    for group in args.groups.split(","):
        start = time.perf_counter()
        print(f"== {group}")
        results[group] = GROUPS[group](params, args.quick)
        print(f"   ({time.perf_counter() - start:.0f} s)")
    if args.json:
        args.json.write_text(json.dumps(results, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
