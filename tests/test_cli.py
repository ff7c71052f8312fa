"""The meshlab-featreg command, run as installed by 'pip install .' in child processes on mesh
files: --help, extract (files like the Python API's, picture, saved filter chain), run-script
(our filters mixed with MeshLab's), batch (folders, globs, parallel workers, a failing mesh
reported and skipped, timeouts), one-line errors for bad command lines, and the README's
example."""

from __future__ import annotations

import csv
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from scipy.spatial import cKDTree

import meshlab_featreg
from conftest import REGISTRY, REPO, load
from meshlab_featreg.io import write_ply
from synthetic import bumpy_sphere, l_prism, with_blobs, with_spikes
from test_render import read_obj_polylines, read_ply_vertices

COMMAND = Path(sys.executable).parent / "meshlab-featreg"
STAGE1 = "compute_scalar_feature_weights_by_hinge_angle"


def cli(*args, cwd: Path, timeout: float = 300) -> subprocess.CompletedProcess:
    assert COMMAND.is_file(), f"{COMMAND} is missing: 'pip install .' installs it"
    return subprocess.run(
        [str(COMMAND), *map(str, args)], cwd=cwd, capture_output=True, text=True, timeout=timeout
    )


@pytest.fixture(scope="module")
def meshes(tmp_path_factory) -> list[Path]:
    """Three small real meshes: registry meshes when extracted, else synthetic ones as files."""
    names = ("rotor", "head", "couplingdown")
    if all((REGISTRY / f"{n}.off").is_file() for n in names):
        return [REGISTRY / f"{n}.off" for n in names]
    folder = tmp_path_factory.mktemp("synthetic")
    samples = {
        "bumps": bumpy_sphere(5, subdivisions=3),
        "dents": bumpy_sphere(3, height=-0.25, subdivisions=3),
        "l_prism": l_prism(3),
    }
    paths = []
    for name, (v, f) in samples.items():
        paths.append(folder / f"{name}.ply")
        write_ply(paths[-1], v, f)
    return paths


@pytest.fixture(scope="module")
def nonmanifold(tmp_path_factory) -> Path:
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    f = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3], [0, 1, 2]])  # edge (0, 1): 3 faces
    path = tmp_path_factory.mktemp("bad") / "nonmanifold.ply"
    write_ply(path, v, f)
    return path


def one_line_error(p: subprocess.CompletedProcess) -> str:
    assert "Traceback" not in p.stderr, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1, p.stderr
    return lines[0]


# ------------------------------------------------------------------------------------- help


@pytest.mark.parametrize(
    "command, words",
    [
        ((), ("extract", "batch", "run-script", "parameters")),
        (("extract",), ("--kinds", "--preset", "--param", "--png", "--save-script", "OUTPREFIX")),
        (("batch",), ("--jobs", "OUTDIR", "--timeout", "glob")),
        (("run-script",), ("FILE.mlx", "OUT", "--layers")),
        (("parameters",), ("presets",)),
    ],
)
def test_help_on_every_command(tmp_path, command, words):
    p = cli(*command, "--help", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert p.stdout.startswith(f"usage: meshlab-featreg {' '.join(command)}".rstrip())
    for word in words:
        assert word in p.stdout


def test_module_entry_point_and_parameter_list(tmp_path):
    p = subprocess.run(
        [sys.executable, "-m", "meshlab_featreg", "parameters"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert p.returncode == 0, p.stderr
    for name in meshlab_featreg.parameter_names():
        assert re.search(rf"^{name}\s", p.stdout, re.M), name
    assert "feature_kind" not in p.stdout
    for preset in meshlab_featreg.PRESET_ORDER:
        assert re.search(rf"^\s+{preset}\s+[\d.]+", p.stdout, re.M), preset


# ---------------------------------------------------------------------------------- extract


def test_extract_writes_what_the_api_gives(meshes, tmp_path):
    mesh = meshes[-1]
    p = cli(
        "extract",
        mesh,
        "-o",
        "out/part",
        "--kinds",
        "concave,convex",
        "--preset",
        "female",
        "--param",
        "threshold=0.5",
        "--param",
        "omega=0.8",
        "--png",
        "out/part.png",
        "--size",
        "300x200",
        "--save-script",
        "out/part.mlx",
        cwd=tmp_path,
    )
    assert p.returncode == 0, p.stderr
    out = tmp_path / "out"
    for name in (
        "part_features.ply",
        "part_concave_boundaries.obj",
        "part_convex_boundaries.obj",
        "part_ridges.obj",
        "part_ravines.obj",
        "part_summary.json",
        "part.png",
        "part.mlx",
    ):
        assert (out / name).is_file() and f"out/{name}" in p.stdout, name
    assert re.search(r"^concave: \d+ raw regions -> \d+ smooth regions", p.stdout, re.M)
    assert re.search(r"^seconds: weights [\d.]+, raw_regions", p.stdout, re.M)

    r = meshlab_featreg.extract(mesh, kinds=("concave", "convex"), preset="female", threshold=0.5, omega=0.8)
    data = read_ply_vertices(out / "part_features.ply")
    assert np.array_equal(data["quality"], r.weights["concave"])  # the first kind's weight
    for kind in r.kinds:
        assert np.array_equal(data[f"{kind}_smooth_region"], r.regions[kind])
        assert np.array_equal(data[f"{kind}_curve"], r.curve_ids[kind])
    points, lines = read_obj_polylines(out / "part_ravines.obj")
    assert len(lines) == len([c for c in r.curves["concave"] if len(c) > 1])
    summary = json.loads((out / "part_summary.json").read_text())
    assert summary["preset"] == "female" and summary["params"]["alpha"] == 0.15
    assert summary["params"]["threshold"] == 0.5 and summary["kinds"] == ["concave", "convex"]
    with Image.open(out / "part.png") as im:
        assert im.format == "PNG" and im.size == (300, 200)

    # The saved chain replays through run-script: each kind's regions on the mesh, and the curve
    # layers beside it.
    p = cli("run-script", "out/part.mlx", mesh, "-o", "replay/part.ply", "--layers", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    replay = read_ply_vertices(tmp_path / "replay" / "part.ply")
    # On a coarse CAD tessellation (couplingdown) the chain splits the long edges first, with
    # MeshLab's midpoint subdivision: the mesh's own vertices come first in the replayed mesh, and
    # where MeshLab's split takes the other of two equally long diagonals the weights move by
    # round-off.
    n = len(r.vertices)
    assert len(replay) == (n if r.prepared is None else len(r.prepared.vertices))
    assert np.array_equal(replay["featreg_convex_region"][:n], r.regions["convex"])
    assert np.array_equal(replay["featreg_concave_region"][:n], r.regions["concave"])
    atol = 0 if r.prepared is None else 1e-12
    assert np.allclose(replay["featreg_concave_weight"][:n], r.weights["concave"], rtol=0, atol=atol)
    ravines = tmp_path / "replay" / "part_ravines.obj"
    assert ravines.is_file() and "replay/part_ravines.obj" in p.stdout
    got, _ = read_obj_polylines(ravines)  # the layer's points (loops without the repeated one)
    want = np.vstack(
        [c[:-1] if len(c) > 2 and np.array_equal(c[0], c[-1]) else c for c in r.curves["concave"]]
    )
    assert got.shape == want.shape
    assert cKDTree(want).query(got)[0].max() < 1e-6 and cKDTree(got).query(want)[0].max() < 1e-6


def test_extract_default_and_folder_prefixes(meshes, tmp_path):
    mesh = meshes[0]
    p = cli("extract", mesh, "-q", cwd=tmp_path)
    assert p.returncode == 0 and p.stdout == "", p.stderr
    assert (tmp_path / f"{mesh.stem}_features.ply").is_file()
    (tmp_path / "results").mkdir()
    p = cli("extract", mesh, "-o", "results", "--kinds", "convex", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    data = read_ply_vertices(tmp_path / "results" / f"{mesh.stem}_features.ply")
    assert "convex_weight" in data.dtype.names and "concave_weight" not in data.dtype.names
    assert not (tmp_path / "results" / f"{mesh.stem}_ravines.obj").exists()


def test_extract_says_when_it_reads_the_faces_turned(tmp_path):
    v, f = bumpy_sphere(3, subdivisions=4)
    write_ply(tmp_path / "outward.ply", v, f)
    write_ply(tmp_path / "inward.ply", v, f[:, ::-1])
    note = "the faces point inward"
    p = cli("extract", "outward.ply", cwd=tmp_path)
    assert p.returncode == 0 and note not in p.stdout, p.stderr
    p = cli("extract", "inward.ply", cwd=tmp_path)
    assert p.returncode == 0 and note in p.stdout, p.stderr
    assert "convex: 3 raw regions" in p.stdout, p.stdout
    p = cli("extract", "inward.ply", "--param", "orientation=1", cwd=tmp_path)
    assert p.returncode == 0 and note not in p.stdout and "concave: 3 raw regions" in p.stdout, p.stdout


def test_extract_says_how_many_spikes_and_small_components_it_found(tmp_path):
    """A bumpy sphere with 30 spikes and 10 floating blobs: the summary says how many of each
    and how to keep or remove them; the clean sphere's says nothing of them."""
    v, f = bumpy_sphere(6, subdivisions=5)
    write_ply(tmp_path / "clean.ply", v, f)
    w, _ = with_spikes(v, f, 30, 3.0)
    write_ply(tmp_path / "scan.ply", *with_blobs(w, f, 10))
    p = cli("extract", "clean.ply", cwd=tmp_path)
    assert p.returncode == 0 and "spikes" not in p.stdout and "small components" not in p.stdout, p.stdout
    p = cli("extract", "scan.ply", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert "30 spikes" in p.stdout and "ignore_spikes=0" in p.stdout, p.stdout
    assert "10 small components (120 vertices)" in p.stdout, p.stdout


# ------------------------------------------------------------------------------- run-script


def test_run_script_replays_meshlab_filters_mixed_with_ours(meshes, tmp_path):
    mesh = meshes[1]
    ms = load(mesh)
    ms.meshing_surface_subdivision_midpoint(iterations=1)  # MeshLab's own
    ms.apply_filter(STAGE1, feature_kind=1)
    ms.apply_filter("compute_selection_raw_feature_regions", threshold=0.3)
    ms.apply_filter("compute_selection_smooth_feature_regions", alpha=0.25)
    ms.compute_color_from_scalar_per_vertex()  # MeshLab's own, after ours
    m = ms.current_mesh()
    expected = m.vertex_custom_scalar_attribute_array("featreg_smooth_region").copy()
    colors = m.vertex_color_matrix().copy()
    layer = ms.mesh(1).vertex_matrix().copy()
    script = tmp_path / "mixed.mlx"
    ms.save_filter_script(str(script))

    p = cli("run-script", script, mesh, "-o", "out/mixed.ply", "--layers", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert re.search(r"^5/5 .*: [\d.]+ s$", p.stdout, re.M)
    data = read_ply_vertices(tmp_path / "out" / "mixed.ply")
    assert len(data) == m.vertex_number() > 0 and (expected >= 0).any()
    assert np.array_equal(data["featreg_smooth_region"], expected)
    got = np.column_stack([data["red"], data["green"], data["blue"]]) / 255.0
    assert np.allclose(got, colors[:, :3], atol=1 / 255 + 1e-9)
    # The layer is named after the mesh without its extension and the kind stage 1 computed.
    points, lines = read_obj_polylines(tmp_path / "out" / "mixed_concave_boundaries.obj")
    assert np.allclose(points, layer, atol=1e-6) and lines


# ------------------------------------------------------------------------------------ batch


def table_rows(stdout: str) -> dict[str, list[str]]:
    """The summary table's rows by mesh file name."""
    rows = {}
    for line in stdout.splitlines():
        cells = line.split()
        if len(cells) == 8 and cells[1] in ("ok", "FAILED"):
            rows[cells[0]] = cells[1:]
    return rows


def test_batch_of_a_folder_and_a_glob_in_parallel(meshes, tmp_path):
    folder = tmp_path / "in"
    folder.mkdir()
    for mesh in meshes[:2]:
        shutil.copy(mesh, folder / mesh.name)
    (folder / "notes.txt").write_text("not a mesh")
    other = tmp_path / "more"
    other.mkdir()
    shutil.copy(meshes[2], other / meshes[2].name)
    p = cli(
        "batch",
        "in",
        f"more/*{meshes[2].suffix}",
        "-o",
        "out",
        "--jobs",
        "2",
        "--png",
        "--size",
        "200",
        cwd=tmp_path,
    )
    assert p.returncode == 0, p.stderr
    rows = table_rows(p.stdout)
    assert set(rows) == {m.name for m in meshes} and all(r[0] == "ok" for r in rows.values())
    assert "3 meshes: 3 done, 0 failed" in p.stdout
    # The progress bar on stderr (one line per finished mesh when stderr is not a terminal).
    progress = [line for line in p.stderr.splitlines() if line.startswith("[")]
    assert len(progress) == 3 and "3/3" in progress[-1] and "#" * 30 in progress[-1]
    for mesh in meshes:
        for suffix in ("_features.ply", "_summary.json", ".png"):
            assert (tmp_path / "out" / f"{mesh.stem}{suffix}").is_file()
    # A mesh's files are those of the Python API, its row the API's counts.
    r = meshlab_featreg.extract(meshes[0])
    data = read_ply_vertices(tmp_path / "out" / f"{meshes[0].stem}_features.ply")
    assert np.array_equal(data["concave_smooth_region"], r.regions["concave"])
    c = r.counts()
    assert rows[meshes[0].name][1:6] == [
        str(len(r.vertices)),
        str(c["convex"]["regions"]),
        str(c["concave"]["regions"]),
        str(c["convex"]["curves"]),
        str(c["concave"]["curves"]),
    ]
    with open(tmp_path / "out" / "batch_summary.csv", newline="") as f:
        assert len(list(csv.reader(f))) == 4


def test_batch_reports_a_failed_mesh_and_goes_on(meshes, nonmanifold, tmp_path):
    # One worker: the failing mesh first, then a good one in the same process.
    p = cli(
        "batch",
        nonmanifold,
        "missing.off",
        meshes[0],
        "-o",
        "out",
        "--jobs",
        "1",
        "--no-repair",
        cwd=tmp_path,
    )
    assert p.returncode == 1
    rows = table_rows(p.stdout)
    assert rows["nonmanifold.ply"][0] == "FAILED" and rows["missing.off"][0] == "FAILED"
    assert rows[meshes[0].name][0] == "ok"
    assert "3 meshes: 1 done, 2 failed" in p.stdout
    failed = [line for line in p.stderr.splitlines() if "failed:" in line]
    assert len(failed) == 2 and "Traceback" not in p.stderr
    assert any("nonmanifold.ply" in line and "non-manifold" in line for line in failed)
    assert any("missing.off" in line and "no such file" in line for line in failed)
    assert (tmp_path / "out" / f"{meshes[0].stem}_features.ply").is_file()
    assert not (tmp_path / "out" / "nonmanifold_features.ply").exists()


def test_batch_gives_up_on_a_mesh_after_the_timeout(meshes, tmp_path):
    # A 900-pixel picture takes far longer than 50 ms: the worker is killed and replaced.
    p = cli(
        "batch", meshes[0], meshes[1], "-o", "out", "--png", "--timeout", "0.05", "--jobs", "1", cwd=tmp_path
    )
    assert p.returncode == 1
    rows = table_rows(p.stdout)
    assert [r[0] for r in rows.values()] == ["FAILED", "FAILED"]
    assert p.stderr.count("timed out after 0.05 s") == 2


# ---------------------------------------------------------------------------- bad arguments


BOGUS_SCRIPT = """<!DOCTYPE FilterScript>
<FilterScript>
 <filter name="No Such Filter">
  <Param value="1" type="RichInt" description="x" name="x"/>
 </filter>
</FilterScript>
"""


@pytest.mark.parametrize(
    "args, status, words",
    [
        ((), 2, "choose a command"),
        (("frobnicate",), 2, "invalid choice"),
        (("extract",), 2, "required: IN"),
        (("extract", "MESH", "--param", "thresh=1"), 2, "thresh: unknown parameter"),
        (("extract", "MESH", "--param", "threshold"), 2, "NAME=VALUE"),
        (("extract", "MESH", "--param", "max_iterations=2.5"), 2, "integer"),
        (("extract", "MESH", "--param", "feature_kind=1"), 2, "--kinds"),
        (("extract", "MESH", "--kinds", "ridges"), 2, "convex, concave"),
        (("extract", "MESH", "--preset", "david"), 2, "buddha_head"),
        (("extract", "MESH", "--size", "5"), 2, "pixels"),
        (("extract", "MESH", "--view", "up"), 2, "AZIMUTH,ELEVATION"),
        (("extract", "missing.off"), 1, "does not exist"),
        (("extract", "MESH", "--param", "dt=-1"), 2, "error: --param dt must be > 0"),
        (("extract", "NONMANIFOLD", "--no-repair"), 1, "non-manifold"),
        (("extract", "MESH", "--png", "picture.jpg"), 2, ".png"),
        (("extract", "MESH", "--save-script", "chain.txt"), 2, ".mlx"),
        (("batch", "MESH"), 2, "-o"),
        (("batch", "MESH", "-o", "out", "--jobs", "0"), 2, "positive"),
        (("batch", "MESH", "-o", "out", "--timeout", "-1"), 2, "--timeout"),
        (("run-script", "missing.mlx", "MESH", "-o", "x.ply"), 1, "does not exist"),
        (("run-script", "BAD_XML", "MESH", "-o", "x.ply"), 1, "not a MeshLab filter script"),
        (("run-script", "BOGUS", "MESH", "-o", "x.ply"), 1, "filter 1 of 1 ('No Such Filter')"),
        (("run-script", "BOGUS", "MESH", "-o", "x"), 2, "extension"),
    ],
)
def test_bad_command_lines_give_one_line_errors(meshes, nonmanifold, tmp_path, args, status, words):
    (tmp_path / "bad.mlx").write_text("<FilterScript><filter")
    (tmp_path / "bogus.mlx").write_text(BOGUS_SCRIPT)
    names = {"MESH": meshes[0], "NONMANIFOLD": nonmanifold, "BAD_XML": "bad.mlx", "BOGUS": "bogus.mlx"}
    p = cli(*[names.get(a, a) for a in args], cwd=tmp_path)
    assert p.returncode == status, (p.returncode, p.stderr)
    line = one_line_error(p)
    assert line.startswith("meshlab-featreg") and "error:" in line and words in line, line


# ------------------------------------------------------------------------------------ README


def test_readme_command_line_example_runs(tmp_path):
    if not (REGISTRY / "lion-head.off").is_file():
        pytest.skip("registry meshes missing: run 'make meshes'")
    text = (REPO / "README.md").read_text()
    section = text[text.index("## Using it from the command line") :]
    commands = re.search(r"```sh\n(.*?)```", section, re.S).group(1)
    (tmp_path / "sample_meshes").symlink_to(REPO / "sample_meshes")  # the README's paths
    env = {**os.environ, "PATH": f"{COMMAND.parent}{os.pathsep}{os.environ.get('PATH', '')}"}
    p = subprocess.run(
        ["bash", "-euo", "pipefail", "-c", commands],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert p.returncode == 0, p.stdout[-2000:] + p.stderr[-3000:]
    out = tmp_path / "out"
    assert (out / "lion-head_features.ply").is_file() and (out / "lion-head.png").is_file()
    assert (out / "lion-head.mlx").is_file() and (out / "batch" / "batch_summary.csv").is_file()
    assert (out / "fandisk_replayed.ply").is_file()
    rows = table_rows(p.stdout)
    assert rows and all(r[0] == "ok" for r in rows.values())


def test_view_without_png_warns_and_a_closed_pipe_ends_quietly(meshes, tmp_path):
    """--view without --png does nothing, so it is said; a reader that closes the pipe early
    (| head -1) ends the command without a traceback or an error line."""
    p = cli("extract", meshes[0], "-o", tmp_path / "out", "--view", "30,20", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert "--view has no effect without --png" in p.stderr
    shell = subprocess.run(
        f"'{COMMAND}' batch '{meshes[0]}' '{meshes[1]}' -o '{tmp_path / 'b'}' | head -1",
        shell=True,
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert shell.stdout.count("\n") == 1
    assert "Traceback" not in shell.stderr and "error" not in shell.stderr.lower(), shell.stderr


# ------------------------------------------------- every subcommand: --json, -q, exit status


def test_every_subcommand_speaks_json_and_keeps_quiet(meshes, tmp_path):
    mesh = meshes[0]
    runs = {
        "extract": ["extract", mesh, "-o", tmp_path / "ex" / "m"],
        "batch": ["batch", mesh, "-o", tmp_path / "batch", "-j", "1"],
        "run-script": ["run-script", "preset_venus", _both_kinds(meshes), "-o", tmp_path / "rs" / "m.ply"],
        "parameters": ["parameters"],
        "scripts": ["scripts"],
    }
    for name, args in runs.items():
        p = cli(*args, "--json", cwd=tmp_path)
        assert p.returncode == 0, (name, p.stderr)
        data = json.loads(p.stdout)
        assert data, name
        q = cli(*args, "-q", cwd=tmp_path)
        assert q.returncode == 0 and q.stdout == "", (name, q.stdout, q.stderr)
    assert {r["name"] for r in json.loads(cli("scripts", "--json", cwd=tmp_path).stdout)} == {
        "default_chain",
        "preset_venus",
        "preset_female",
        "preset_male",
    }


def _both_kinds(meshes: list[Path]) -> Path:
    """A mesh with regions of both kinds (a shipped chain stops at a kind without any)."""
    lion = REGISTRY / "lion-head.off"
    return lion if lion.is_file() else meshes[0]


def test_shipped_script_by_name(meshes, tmp_path):
    p = cli("run-script", "default_chain", _both_kinds(meshes), "-o", tmp_path / "m.ply", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert "default_chain.mlx on" in p.stdout and (tmp_path / "m.ply").is_file()
    p = cli("run-script", "no_such_script", meshes[0], "-o", tmp_path / "n.ply", cwd=tmp_path)
    assert p.returncode == 1 and "no_such_script" in p.stderr


def test_usage_errors_exit_2_before_any_work(meshes, tmp_path):
    mesh = meshes[0]
    cases = [
        ["extract", mesh, "-o", tmp_path / "a" / "m", "--param", "alpha=-1"],  # refused by the filter
        ["extract", mesh, "-o", tmp_path / "a" / "m", "--param", "window=2.5"],  # not an integer
        ["batch", mesh, "-o", tmp_path / "b", "--param", "alpha=3"],
        ["run-script", "default_chain", mesh, "-o", tmp_path / "c" / "m.nosuchformat"],
        ["extract", mesh, "-o", tmp_path / "a" / "m", "--png", tmp_path / "a" / "m.jpg"],
    ]
    for args in cases:
        p = cli(*args, cwd=tmp_path)
        assert p.returncode == 2, (args, p.returncode, p.stderr)
        assert p.stderr.count("\n") == 1 and "Traceback" not in p.stderr, p.stderr
    for folder in ("a", "b", "c"):
        assert not (tmp_path / folder).exists(), folder  # nothing was written
