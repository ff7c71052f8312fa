"""``meshlab-featreg batch`` on a real Dask cluster and in local mode, with faults: a real
``dask scheduler`` and two ``dask worker`` processes on 127.0.0.1 (free ports, killed with their
process groups at the end), a dozen generated meshes and a broken one; workers killed with
SIGKILL while they run a chosen mesh (once: it runs again; twice: it fails), the batch process
itself killed and resumed, time-outs, an unreachable scheduler, and the same files in both
modes: byte-equal, except the ``timings``/``kind_timings`` of the summary JSON (and so that
file's size in the manifest) and the ``seconds`` of the manifest's row, which are measured.

The workers are found through the run folder's attempt markers (``<name>.start-<n>`` holding
the host and the pid of the process that runs the mesh)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

import meshlab_featreg
from dask_cluster import DaskCluster, free_port, kill_group
from meshlab_featreg.io import TMP_MARK, read_obj_polylines, read_ply, write_ply
from synthetic import bumpy_sphere

if not os.environ.get("CI"):
    pytest.importorskip("distributed", reason="pip install meshlab-featreg[cluster]")

COMMAND = Path(sys.executable).parent / "meshlab-featreg"
N_MESHES = 12
ONCE, TWICE = "m03", "m08"  # the meshes whose worker is killed once, and twice


@dataclass
class Run:
    returncode: int
    stdout: str
    stderr: str
    killed: dict[str, list[int]]  # mesh name -> pids killed while running it


@pytest.fixture(scope="module")
def inputs(tmp_path_factory) -> Path:
    """Twelve bumpy spheres (10K vertices; the two whose workers get killed 40K, so that they
    are still running when the kill comes) and a broken mesh that stage 1 refuses."""
    folder = tmp_path_factory.mktemp("inputs")
    for k in range(N_MESHES):
        name = f"m{k:02d}"
        v, f = bumpy_sphere(
            3 + k % 5, height=0.25 if k % 2 else -0.2, subdivisions=6 if name in (ONCE, TWICE) else 5
        )
        write_ply(folder / f"{name}.ply", v, f)
    # A single triangle: no interior edge, which no repair mends.
    write_ply(
        folder / "broken.ply", np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float), np.array([[0, 1, 2]])
    )
    return folder


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    with DaskCluster(workers=2, logs=tmp_path_factory.mktemp("dask-logs")) as c:
        yield c


def _marker_pid(out: Path, name: str, attempt: int) -> int | None:
    for marker in out.glob(f".featreg-run-*/{name}.start-{attempt}"):
        words = marker.read_text().split()
        if len(words) == 2:
            return int(words[1])
    return None


def run_batch(
    *args: object,
    out: Path,
    kills: dict[str, int] | None = None,
    kill_batch_after: int | None = None,
    timeout: float = 150,
) -> Run:
    """Run the command (a process group of its own, killed at the end whatever happens); kill
    the worker process running mesh ``name`` as soon as it starts, ``kills[name]`` times; with
    ``kill_batch_after``, SIGKILL the batch process once that many manifests are written."""
    kills = dict(kills or {})
    killed: dict[str, list[int]] = {name: [] for name in kills}
    logs = out.parent / f"{out.name}-logs"
    logs.mkdir(exist_ok=True)
    with open(logs / "stdout", "w+") as so, open(logs / "stderr", "w+") as se:
        p = subprocess.Popen(
            [str(COMMAND), "batch", *map(str, args), "-o", str(out)],
            stdout=so,
            stderr=se,
            stdin=subprocess.DEVNULL,
            start_new_session=True,
        )
        try:
            deadline = time.monotonic() + timeout
            while p.poll() is None:
                assert time.monotonic() < deadline, "batch did not finish"
                for name, times in kills.items():
                    attempt = len(killed[name]) + 1
                    pid = _marker_pid(out, name, attempt) if attempt <= times else None
                    if pid is not None:
                        os.kill(pid, signal.SIGKILL)
                        killed[name].append(pid)
                if kill_batch_after and len(list(out.glob("*_manifest.json"))) >= kill_batch_after:
                    os.kill(p.pid, signal.SIGKILL)
                    p.wait()
                time.sleep(0.01)
        finally:
            kill_group(p)
        so.seek(0)
        se.seek(0)
        return Run(p.returncode, so.read(), se.read(), killed)


def statuses(stdout: str) -> dict[str, str]:
    rows = {}
    for line in stdout.splitlines():
        cells = line.split()
        if len(cells) == 8 and cells[1] in ("ok", "FAILED", "skipped"):
            rows[cells[0]] = cells[1]
    return rows


def manifests(out: Path) -> dict[str, dict]:
    return {p.name[: -len("_manifest.json")]: json.loads(p.read_text()) for p in out.glob("*_manifest.json")}


def assert_no_partial_files(out: Path) -> None:
    """No temporary file or run folder left; every file reads completely; every manifest's
    outputs are there with their sizes."""
    assert not list(out.glob(f".*{TMP_MARK}*")), list(out.iterdir())
    assert not list(out.glob(".featreg-run-*"))
    for path in out.iterdir():
        if path.suffix == ".ply":
            vertices, faces, _ = read_ply(path)
            assert len(vertices) and len(faces), path
        elif path.suffix == ".obj":
            read_obj_polylines(path)
            assert path.read_text().endswith("\n"), path
        elif path.suffix in (".json", ".csv"):
            text = path.read_text()
            assert text.endswith("\n"), path
            if path.suffix == ".json":
                json.loads(text)
    for _name, m in manifests(out).items():
        for output, size in m["outputs"].items():
            assert (out / output).stat().st_size == size, output


def assert_same_outputs(a: Path, b: Path, names: set[str]) -> None:
    """The files of each mesh in ``names`` are the same in both folders: byte for byte but for
    the measured timings of the summary JSON, and so the summary's size in the manifest, and the
    seconds of the manifest's row."""
    ma, mb = manifests(a), manifests(b)
    for name in names:
        assert ma[name]["outputs"].keys() == mb[name]["outputs"].keys(), name
        for output in ma[name]["outputs"]:
            if output.endswith("_summary.json"):
                ja, jb = (json.loads((d / output).read_text()) for d in (a, b))
                for key in ("timings", "kind_timings"):
                    ja.pop(key), jb.pop(key)
                assert ja == jb, output
            else:
                assert (a / output).read_bytes() == (b / output).read_bytes(), output
        for m in (ma[name], mb[name]):  # the measured parts
            m["row"].pop("seconds")
            m["outputs"].pop(f"{name}_summary.json")
        assert ma[name] == mb[name], name


@pytest.fixture(scope="module")
def local_run(inputs, tmp_path_factory) -> tuple[Path, Run]:
    """Local mode with two workers; the worker running ONCE killed once, TWICE's twice."""
    out = tmp_path_factory.mktemp("local") / "out"
    run = run_batch(inputs, "--jobs", "2", out=out, kills={ONCE: 1, TWICE: 2})
    return out, run


def test_local_mode_reruns_a_mesh_whose_worker_died_once(local_run):
    out, run = local_run
    assert run.returncode == 1, run.stderr
    assert len(run.killed[ONCE]) == 1 and len(run.killed[TWICE]) == 2, run.killed
    rows = statuses(run.stdout)
    assert rows.pop("broken.ply") == "FAILED" and rows.pop(f"{TWICE}.ply") == "FAILED"
    assert set(rows.values()) == {"ok"} and len(rows) == N_MESHES - 1
    assert f"{TWICE}.ply: worker process died twice while running it (killed by signal 9)" in run.stderr
    assert "broken.ply: " in run.stderr and "no interior edge" in run.stderr
    assert set(manifests(out)) == {f"m{k:02d}" for k in range(N_MESHES)} - {TWICE}
    assert_no_partial_files(out)


def test_cluster_survives_killed_workers_with_the_local_files(cluster, inputs, local_run, tmp_path):
    """Workers killed with SIGKILL mid-run: the mesh runs again on a worker (the nanny
    restarts the dead one), a mesh that kills its worker twice fails with that reason, the run
    completes, no partial file remains, and every file is the local mode's."""
    cluster.wait_for_workers()
    out = tmp_path / "out"
    run = run_batch(inputs, "--scheduler", cluster.address, out=out, kills={ONCE: 1, TWICE: 2})
    assert run.returncode == 1, run.stderr
    assert len(run.killed[ONCE]) == 1 and len(run.killed[TWICE]) == 2, run.killed
    assert statuses(run.stdout) == statuses(local_run[1].stdout), run.stderr
    assert f"{TWICE}.ply: worker process died twice while running it" in run.stderr
    progress = [line for line in run.stderr.splitlines() if line.startswith("[")]
    assert len(progress) == N_MESHES + 1 and f"{N_MESHES + 1}/{N_MESHES + 1}, 2 failed" in progress[-1]
    assert_no_partial_files(out)
    done = {f"m{k:02d}" for k in range(N_MESHES)} - {TWICE}
    assert set(manifests(out)) == done
    assert_same_outputs(local_run[0], out, done)
    csv = (out / "batch_summary.csv").read_text().splitlines()
    assert len(csv) == N_MESHES + 2 and csv[0].endswith(",error")


def test_resume_after_the_batch_process_is_killed(cluster, inputs, local_run, tmp_path):
    """SIGKILL the batch process once 4 meshes are written; --resume skips those, runs the
    rest, and the result is the complete set (the local mode's files)."""
    cluster.wait_for_workers()
    out = tmp_path / "out"
    first = run_batch(inputs, "--scheduler", cluster.address, out=out, kill_batch_after=4)
    assert first.returncode == -signal.SIGKILL, first.stderr
    before = {name: m for name, m in manifests(out).items()}
    assert 4 <= len(before) < N_MESHES
    stamps = {name: (out / f"{name}_features.ply").stat().st_mtime_ns for name in before}
    time.sleep(1)  # let the tasks that were running end (the scheduler cancels the rest)
    second = run_batch(inputs, "--scheduler", cluster.address, "--resume", out=out)
    assert second.returncode == 1, second.stderr  # the broken mesh
    rows = statuses(second.stdout)
    skipped = {name[:-4] for name, status in rows.items() if status == "skipped"}
    assert set(before) <= skipped and rows.pop("broken.ply") == "FAILED"
    assert set(rows.values()) <= {"ok", "skipped"} and len(rows) == N_MESHES
    assert f"{len(skipped)} skipped (complete, --resume)" in second.stdout
    for name in before:  # not written again
        assert (out / f"{name}_features.ply").stat().st_mtime_ns == stamps[name]
    assert_no_partial_files(out)
    assert set(manifests(out)) == {f"m{k:02d}" for k in range(N_MESHES)}
    assert_same_outputs(local_run[0], out, set(manifests(local_run[0])))
    third = run_batch(
        inputs, "--scheduler", cluster.address, "--resume", "--param", "alpha=0.3", out=out
    )  # other parameters: everything runs again
    assert set(statuses(third.stdout).values()) == {"ok", "FAILED"}


def test_time_outs_on_the_cluster_through_the_python_api(cluster, inputs, tmp_path):
    """--timeout kills the worker that runs too long; the mesh fails as timed out, is not run
    again, and the cluster gets its worker back."""
    cluster.wait_for_workers()
    meshes = [inputs / "m00.ply", inputs / "m01.ply"]
    outcomes = meshlab_featreg.batch(
        meshes, tmp_path / "out", scheduler=cluster.address, timeout=0.05, png=True
    )
    assert [o.error for o in outcomes] == ["timed out after 0.05 s"] * 2
    assert [o.status for o in outcomes] == ["FAILED", "FAILED"]
    assert_no_partial_files(tmp_path / "out")
    cluster.wait_for_workers(timeout=60)
    outcomes = meshlab_featreg.batch(meshes, tmp_path / "out", scheduler=cluster.address)
    assert [o.status for o in outcomes] == ["ok", "ok"]
    assert outcomes[0].row["vertices"] == 10242


def test_an_unreachable_scheduler_fails_at_once_in_one_line(inputs, tmp_path):
    start = time.monotonic()
    p = subprocess.run(
        [
            str(COMMAND),
            "batch",
            str(inputs),
            "-o",
            str(tmp_path / "out"),
            "--scheduler",
            f"tcp://127.0.0.1:{free_port()}",
            "--connect-timeout",
            "1",
        ],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert p.returncode == 1 and time.monotonic() - start < 15
    assert p.stderr.count("\n") == 1 and "cannot reach the Dask scheduler" in p.stderr, p.stderr
    assert not (tmp_path / "out").exists()  # before any work
    p = subprocess.run(
        [str(COMMAND), "batch", str(inputs), "-o", str(tmp_path / "out"), "--scheduler", "tcp://127.0.0.1"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert p.returncode == 1 and p.stderr.count("\n") == 1 and "scheduler:" in p.stderr


def test_without_distributed_local_mode_works_and_scheduler_says_what_to_install(inputs, tmp_path):
    code = (
        "import sys; sys.modules['distributed'] = None\n"
        "from meshlab_featreg.cli import main\n"
        f"assert main(['batch', {str(inputs / 'm00.ply')!r}, '-o', {str(tmp_path)!r}, "
        "'--no-progress']) == 0\n"
        f"sys.exit(main(['batch', {str(inputs / 'm00.ply')!r}, '-o', {str(tmp_path)!r}, "
        "'--scheduler', 'tcp://127.0.0.1:8786']))\n"
    )
    p = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=tmp_path
    )
    assert p.returncode == 1, p.stderr
    assert p.stderr.strip().splitlines() == [
        "meshlab-featreg batch: error: a Dask scheduler needs the distributed package: "
        "pip install meshlab-featreg[cluster]"
    ]
    assert (tmp_path / "m00_manifest.json").is_file()
