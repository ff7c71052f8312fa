"""The engine of ``meshlab-featreg batch`` and of :func:`meshlab_featreg.batch`: the four stages
on many meshes, each mesh a task in a process of its own.

- **Tasks.** :func:`run_task` runs :func:`meshlab_featreg.extract` on one mesh, writes the files
  of :meth:`FeatureResult.save` (and the picture), each atomically, and then, last, the mesh's
  manifest ``<prefix>_manifest.json`` (input size and mtime, options, package version, output
  sizes): a set of outputs without its manifest is incomplete.
- **Executors.** Locally (:func:`run_local`), one single-process
  ``concurrent.futures.ProcessPoolExecutor`` per job slot: a worker that dies breaks only its own
  executor, so the crash is its mesh's, and the slot gets a new one. On a Dask cluster
  (:func:`run_dask`, ``scheduler="tcp://host:port"``), one Dask task per mesh; the package
  needs ``distributed`` (``pip install meshlab-featreg[cluster]``) only for that.
- **Faults.** A mesh whose worker process dies is run again once (on a cluster, wherever the
  scheduler sends it); a second death fails it. ``timeout``: a watchdog thread in the worker
  notes the time-out in the run's folder and kills its own process, and the mesh fails as timed
  out (not run again). Both modes count a mesh's attempts in files of a run folder
  ``OUTDIR/.featreg-run-<token>/`` (removed at the end), so a cluster's
  ``distributed.scheduler.allowed-failures`` need not be changed; a ``KilledWorker`` from a
  scheduler that allows fewer failures is reported the same way.
- **Resume.** With ``resume``, a mesh whose manifest matches (same input size and mtime, same
  options and resolved parameters, same package version, every output file there with its
  size) is skipped.

Every path handed to a task is absolute: on a cluster the workers must see the inputs and the
output folder at the same paths (a shared filesystem).
"""

from __future__ import annotations

import collections
import concurrent.futures as cf
import contextlib
import csv
import ctypes
import glob
import json
import multiprocessing
import os
import secrets
import shutil
import signal
import socket
import sys
import threading
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, TextIO

#: File name endings that ``batch`` picks up inside folders (formats MeshLab reads).
MESH_SUFFIXES = (
    ".off",
    ".ply",
    ".obj",
    ".stl",
    ".wrl",
    ".3ds",
    ".dae",
    ".ptx",
    ".vmi",
    ".gltf",
    ".glb",
    ".x3d",
    ".xyz",
)
#: ``<prefix>`` + this: the manifest written after a mesh's other outputs.
MANIFEST_SUFFIX = "_manifest.json"
MANIFEST_FORMAT = 1
#: The per-run folder of attempt and time-out markers inside the output folder.
RUN_DIR_PREFIX = ".featreg-run-"
#: Runs of one mesh whose worker process died before it is failed.
MAX_ATTEMPTS = 2
#: Seconds to wait for the scheduler (and for its first worker) before giving up.
CONNECT_TIMEOUT = 5.0
CLUSTER_INSTALL = "pip install meshlab-featreg[cluster]"

Done = Callable[[int, Mapping[str, Any]], None]


def one_line(e: BaseException) -> str:
    """An exception's message on one line (its type when it has none)."""
    return " ".join(str(e).split()) or type(e).__name__


def package_version() -> str:
    """The version of this package (in the process that runs it: a worker's, on a cluster)."""
    from .. import __version__

    return __version__


# --------------------------------------------------------------------------------- inputs


def expand_inputs(items: Sequence[str]) -> tuple[list[Path], list[tuple[str, str]]]:
    """The mesh files named by ``items`` (files, folders, glob patterns), each once in the
    order given, and the items that name none as ``(item, reason)``."""
    found: list[Path] = []
    missing: list[tuple[str, str]] = []
    seen: set[Path] = set()

    def add(path: Path) -> None:
        key = path.resolve()
        if key not in seen:
            seen.add(key)
            found.append(path)

    for item in items:
        path = Path(item)
        if path.is_dir():
            meshes = sorted(p for p in path.iterdir() if p.is_file() and p.suffix.lower() in MESH_SUFFIXES)
            if not meshes:
                missing.append((item, "folder without mesh files"))
            for p in meshes:
                add(p)
        elif path.is_file():
            add(path)
        elif glob.has_magic(item):
            files = [p for p in sorted(Path(p) for p in glob.glob(item, recursive=True)) if p.is_file()]
            if not files:
                missing.append((item, "no file matches"))
            for p in files:
                add(p)
        else:
            missing.append((item, "no such file or folder"))
    return found, missing


def unique_prefixes(meshes: Sequence[Path], out: Path) -> list[Path]:
    """``OUTDIR/<stem>``, with ``-2``, ``-3``... for meshes of the same name."""
    used: dict[str, int] = {}
    prefixes = []
    for mesh in meshes:
        n = used.get(mesh.stem, 0) + 1
        used[mesh.stem] = n
        prefixes.append(out / (mesh.stem if n == 1 else f"{mesh.stem}-{n}"))
    return prefixes


# ------------------------------------------------------------------------------ manifests


@dataclass(frozen=True)
class Task:
    """One mesh of a batch, as sent to a worker (absolute paths).

    options: ``kinds``, ``preset``, ``params`` (as given), ``png``, ``render`` (picture
    options); key: what the manifest records of them (with every resolved parameter) and
    resume compares; run_dir: the run's folder of markers; timeout: seconds or None."""

    index: int
    mesh: str
    prefix: str
    options: Mapping[str, Any]
    key: Mapping[str, Any]
    run_dir: str
    timeout: float | None = None

    @property
    def name(self) -> str:
        return Path(self.prefix).name


def manifest_path(prefix: str | os.PathLike[str]) -> Path:
    prefix = Path(prefix)
    return prefix.with_name(prefix.name + MANIFEST_SUFFIX)


def options_key(options: Mapping[str, Any], resolved: Mapping[str, Any]) -> dict[str, Any]:
    """The options as the manifest records them: kinds, preset, refine, repair, every stage parameter's
    resolved value, and the picture options when a picture is written (as JSON values)."""
    key = {
        "kinds": list(options["kinds"]),
        "preset": options["preset"],
        "refine": options["refine"],
        "repair": options["repair"],
        "params": dict(resolved),
        "png": bool(options["png"]),
        "render": options["render"] if options["png"] else None,
    }
    return json.loads(json.dumps(key))


def input_stamp(mesh: str) -> dict[str, Any]:
    """The input as the manifest records it: path, size in bytes, mtime in nanoseconds."""
    st = os.stat(mesh)
    return {"path": mesh, "size": st.st_size, "mtime_ns": st.st_mtime_ns}


def write_manifest(
    task: Task, stamp: Mapping[str, Any], outputs: Iterable[Path], row: Mapping[str, Any]
) -> Path:
    """Write the manifest of a finished mesh (last: it marks its set of files complete)."""
    from ..io import write_text_atomic

    data = {
        "format": MANIFEST_FORMAT,
        "package": "meshlab-featreg",
        "version": package_version(),
        "input": dict(stamp),
        "options": dict(task.key),
        "outputs": {p.name: p.stat().st_size for p in outputs},
        "row": dict(row),
    }
    return write_text_atomic(manifest_path(task.prefix), json.dumps(data, indent=2, sort_keys=True) + "\n")


def completed_row(task: Task) -> dict[str, Any] | None:
    """The summary row of the manifest of ``task``'s mesh if its outputs are complete and
    were made from the same input (size, mtime), options and package version; else None."""
    try:
        data = json.loads(manifest_path(task.prefix).read_text(encoding="utf-8"))
        stamp = input_stamp(task.mesh)
    except (OSError, ValueError):
        return None
    if (
        not isinstance(data, dict)
        or data.get("format") != MANIFEST_FORMAT
        or data.get("version") != package_version()
        or data.get("input") != stamp
        or data.get("options") != task.key
    ):
        return None
    outputs = data.get("outputs")
    if not isinstance(outputs, dict) or not outputs:
        return None
    folder = Path(task.prefix).parent
    for name, size in outputs.items():
        path = folder / name
        if not path.is_file() or path.stat().st_size != size:
            return None
    row = data.get("row")
    return dict(row) if isinstance(row, dict) else {}


# ---------------------------------------------------------------------------------- tasks


_PROCESS_LOCK = threading.Lock()  # pymeshlab keeps per-process state: one mesh at a time


def timed_out(timeout: float | None) -> str:
    return f"timed out after {timeout:g} s"


def died(times: int, how: str | None = None) -> str:
    count = "twice" if times == 2 else "once" if times == 1 else f"{times} times"
    return f"worker process died {count} while running it" + (f" ({how})" if how else "")


def _timeout_marker(task: Task) -> Path:
    return Path(task.run_dir) / f"{task.name}.timeout"


def _start_attempt(task: Task) -> str | None:
    """Note a new attempt at the task in its run folder; the error if it timed out before or
    its worker died :data:`MAX_ATTEMPTS` times (an attempt that ended normally is not run
    again)."""
    if _timeout_marker(task).exists():
        return timed_out(task.timeout)
    for attempt in range(1, MAX_ATTEMPTS + 1):
        try:
            fd = os.open(
                Path(task.run_dir) / f"{task.name}.start-{attempt}",
                os.O_CREAT | os.O_EXCL | os.O_WRONLY,
                0o644,
            )
        except FileExistsError:
            continue
        except OSError:  # no run folder (e.g. removed): run without the count
            return None
        with os.fdopen(fd, "w") as f:
            f.write(f"{socket.gethostname()} {os.getpid()}\n")
        return None
    return died(MAX_ATTEMPTS)


class _Watchdog:
    """After ``timeout`` seconds: write the task's time-out marker and kill this process (the
    only way to stop native code); :meth:`cancel` when the task ends first."""

    def __init__(self, task: Task):
        self._marker = _timeout_marker(task)
        self._ended = threading.Event()
        self._timer = None
        if task.timeout:
            self._timer = threading.Timer(task.timeout, self._fire)
            self._timer.daemon = True
            self._timer.start()

    def _fire(self) -> None:
        if self._ended.is_set():
            return
        with contextlib.suppress(OSError):
            self._marker.write_text(f"{os.getpid()}\n", encoding="utf-8")
        os.kill(os.getpid(), signal.SIGKILL)

    def cancel(self) -> None:
        self._ended.set()
        if self._timer is not None:
            self._timer.cancel()


def summary_row(result: Any, seconds: float) -> dict[str, Any]:
    """A mesh's row of the summary: vertices, regions and curves per kind, seconds."""
    row: dict[str, Any] = {"vertices": len(result.vertices)}
    for kind in ("convex", "concave"):
        c = result.by_kind[kind].counts() if kind in result.by_kind else None
        row[f"{kind}_regions"] = c["regions"] if c else None
        row[f"{kind}_curves"] = c["curves"] if c else None
    row["seconds"] = seconds
    return row


def produce(task: Task) -> dict[str, Any]:
    """Extract, save (and render) one mesh, then write its manifest; its summary row."""
    from ..pipeline import extract

    with contextlib.suppress(FileNotFoundError):  # the old set is incomplete from now on
        manifest_path(task.prefix).unlink()
    stamp = input_stamp(task.mesh)
    start = time.perf_counter()
    o = task.options
    result = extract(
        task.mesh, kinds=o["kinds"], preset=o["preset"], refine=o["refine"], repair=o["repair"], **o["params"]
    )
    paths = result.save(task.prefix)
    if o["png"]:
        paths.append(result.render(task.prefix + ".png", **o["render"]))
    row = summary_row(result, time.perf_counter() - start)
    write_manifest(task, stamp, paths, row)
    return row


def _result_path(task: Task) -> Path:
    return Path(task.run_dir) / f"{task.name}.result.json"


def task_result(task: Task) -> dict[str, Any] | None:
    """The result that a run of ``task`` left in the run folder, if one ended."""
    try:
        data = json.loads(_result_path(task).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) and "error" in data else None


def run_task(task: Task) -> dict[str, Any]:
    """One mesh, in a worker process (local or a Dask worker): ``{"row": ..., "error": None}``
    or ``{"row": None, "error": message}``; never raises for a mesh's failure. The result is
    also written to the run folder: run again (a Dask worker that held it died), the task
    returns it without extracting the mesh again."""
    with _PROCESS_LOCK:
        result = task_result(task)
        if result is None:
            result = _attempt(task)
            from ..io import write_text_atomic

            with contextlib.suppress(OSError):
                write_text_atomic(_result_path(task), json.dumps(result) + "\n")
        return result


def _attempt(task: Task) -> dict[str, Any]:
    error = _start_attempt(task)
    if error is not None:
        return {"row": None, "error": error}
    try:
        from ..plugin import load

        load()
    except Exception as e:
        return {"row": None, "error": one_line(e)}
    watchdog = _Watchdog(task)
    try:
        return {"row": produce(task), "error": None}
    except Exception as e:
        return {"row": None, "error": one_line(e)}
    finally:
        watchdog.cancel()


def after_death(task: Task, attempts: int, how: str | None = None) -> str | None:
    """The error of a task whose worker process died at its ``attempts``-th run, or None to
    run it again."""
    if _timeout_marker(task).exists():
        return timed_out(task.timeout)
    return died(attempts, how) if attempts >= MAX_ATTEMPTS else None


# ------------------------------------------------------------------------- local executor


def _init_local_worker() -> None:
    """A local worker process: killed with its parent (Linux), plugin loaded up front."""
    with contextlib.suppress(Exception):
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    with contextlib.suppress(Exception):  # a failure is reported by every task
        from ..plugin import load

        load()


def _exit_status(executor: cf.ProcessPoolExecutor) -> str | None:
    """How the dead process of a broken single-process executor ended, if it can be told;
    shuts the executor down."""
    processes = list((getattr(executor, "_processes", None) or {}).values())
    executor.shutdown(wait=True)  # joins the process
    for p in processes:
        code = p.exitcode
        if code is not None and code != 0:
            return f"killed by signal {-code}" if code < 0 else f"exit status {code}"
    return None


def _close(executor: cf.ProcessPoolExecutor, kill: bool) -> None:
    if kill:
        for p in list((getattr(executor, "_processes", None) or {}).values()):
            with contextlib.suppress(Exception):
                p.kill()
    executor.shutdown(wait=not kill, cancel_futures=True)


def run_local(tasks: Sequence[Task], jobs: int, done: Done) -> None:
    """Run ``tasks`` in up to ``jobs`` worker processes, calling ``done(index, result)`` as
    each ends. A slot whose process dies gets a new one; the mesh is run again once."""
    ctx = multiprocessing.get_context("spawn")  # no fork of a process that may hold Qt state
    slots: list[cf.ProcessPoolExecutor | None] = [None] * min(jobs, len(tasks))
    pending = collections.deque(range(len(tasks)))
    attempts: collections.Counter[int] = collections.Counter()
    running: dict[cf.Future, tuple[int, int]] = {}
    finished = False
    try:
        while pending or running:
            busy = {slot for slot, _ in running.values()}
            for slot in range(len(slots)):
                if pending and slot not in busy:
                    if slots[slot] is None:
                        slots[slot] = cf.ProcessPoolExecutor(1, ctx, _init_local_worker)
                    i = pending.popleft()
                    running[slots[slot].submit(run_task, tasks[i])] = (slot, i)  # type: ignore
            ready, _ = cf.wait(running, return_when=cf.FIRST_COMPLETED)
            for future in ready:
                slot, i = running.pop(future)
                try:
                    done(i, future.result())
                    continue
                except cf.process.BrokenProcessPool:
                    how = _exit_status(slots[slot])  # type: ignore[arg-type]
                    slots[slot] = None
                except Exception as e:  # e.g. a result that cannot be sent back
                    done(i, {"row": None, "error": one_line(e)})
                    continue
                attempts[i] += 1
                error = after_death(tasks[i], attempts[i], how)
                if error is None:
                    pending.appendleft(i)
                else:
                    done(i, {"row": None, "error": error})
        finished = True
    finally:
        for executor in slots:
            if executor is not None:
                _close(executor, kill=not finished)


# --------------------------------------------------------------------------- Dask executor


def _distributed() -> Any:
    try:
        import distributed
    except ImportError:
        raise ImportError(f"a Dask scheduler needs the distributed package: {CLUSTER_INSTALL}") from None
    return distributed


def connect(address: str, timeout: float = CONNECT_TIMEOUT) -> Any:
    """A ``distributed.Client`` of the scheduler at ``address``, checked before any work: it
    answers within ``timeout`` seconds, has a worker, and every worker runs this version of
    the package. ``ConnectionError`` or ``RuntimeError`` (one line) otherwise."""
    distributed = _distributed()
    from distributed.comm import parse_address
    from distributed.comm.registry import get_backend

    try:
        scheme, location = parse_address(address)
        get_backend(scheme).get_address_host_port(location)
    except (ValueError, TypeError) as e:
        raise ValueError(
            f"scheduler: {address!r} is not a Dask scheduler address such as tcp://host:8786 ({one_line(e)})"
        ) from None
    try:
        client = distributed.Client(address, timeout=timeout, set_as_default=False)
    except (OSError, TimeoutError, ValueError, TypeError) as e:
        detail = "" if "Timed out" in str(e) else f": {one_line(e)}"
        raise ConnectionError(
            f"cannot reach the Dask scheduler at {address} within {timeout:g} s{detail}"
        ) from None
    try:
        _check_workers(client, address, timeout)
    except BaseException:
        client.close()
        raise
    return client


def _check_workers(client: Any, address: str, timeout: float) -> None:
    try:
        client.wait_for_workers(1, timeout=timeout)
    except (TimeoutError, OSError):
        raise ConnectionError(
            f"no worker is connected to the Dask scheduler at {address} (waited {timeout:g} s)"
        ) from None
    mine = package_version()
    for worker, version in client.run(package_version, on_error="return").items():
        if isinstance(version, BaseException):
            raise RuntimeError(
                f"worker {worker} cannot run meshlab-featreg "
                f"({one_line(version)}): install it on every worker"
            )
        if version != mine:
            raise RuntimeError(f"worker {worker} has meshlab-featreg {version}, this is {mine}")


def check_shared(client: Any, out: Path) -> None:
    """``RuntimeError`` unless every worker sees the folder ``out``."""
    for worker, seen in client.run(os.path.isdir, str(out), on_error="return").items():
        if seen is not True:
            raise RuntimeError(
                f"worker {worker} does not see the output folder {out}: the "
                "workers need the inputs and outputs on a shared filesystem, "
                "at the same paths"
            )


def _dask_result(future: Any, task: Task, distributed: Any) -> Mapping[str, Any]:
    """A finished Dask task's result, read from the run folder (not fetched from the worker
    that holds it, which may be dead by now) when it is there."""
    try:
        if future.status == "finished":
            return task_result(task) or future.result()
        future.result()  # raises the task's exception
        return {"row": None, "error": f"task {future.status}"}
    except distributed.KilledWorker as e:  # the scheduler's limit came before the task's own
        if _timeout_marker(task).exists():
            return {"row": None, "error": timed_out(task.timeout)}
        times = getattr(e, "allowed_failures", MAX_ATTEMPTS - 1) + 1
        return {"row": None, "error": died(times, "KilledWorker")}
    except Exception as e:  # e.g. the package missing on a worker, a lost scheduler
        return {"row": None, "error": one_line(e)}


def run_dask(client: Any, tasks: Sequence[Task], done: Done) -> None:
    """Run ``tasks`` as Dask tasks on ``client``'s cluster (in order of priority), calling
    ``done(index, result)`` as each ends; the unfinished ones are cancelled on the way out."""
    distributed = _distributed()
    token = secrets.token_hex(4)
    by_key = {}
    futures = []
    for task in tasks:
        future = client.submit(
            run_task, task, key=f"featreg-batch-{token}-{task.index}", pure=False, priority=-task.index
        )
        by_key[future.key] = task
        futures.append(future)
    try:
        for future in distributed.as_completed(futures, loop=client.loop):
            task = by_key[future.key]
            result = _dask_result(future, task, distributed)
            future.release()  # the worker may drop it: a lost result is not computed again
            done(task.index, result)
    finally:
        with contextlib.suppress(Exception):
            client.cancel(futures)


# ------------------------------------------------------------------------ progress, table


@dataclass
class BatchOutcome:
    """One mesh of a batch: its row of the summary (None if it failed) or the error;
    ``skipped`` when ``resume`` found its outputs complete."""

    mesh: str
    row: dict[str, Any] | None = None
    error: str | None = None
    skipped: bool = False

    @property
    def status(self) -> str:
        return "FAILED" if self.error is not None else "skipped" if self.skipped else "ok"


class Progress:
    """Progress on ``stream``: tqdm's bar on a terminal, one line per finished mesh otherwise
    (logs), with the count of failures."""

    def __init__(self, total: int, stream: TextIO, enabled: bool = True):
        self.total, self.stream, self.enabled = total, stream, enabled
        self.done = self.failed = 0
        self.start = time.perf_counter()
        self.bar = None
        if enabled and stream.isatty():
            from tqdm import tqdm

            self.bar = tqdm(total=total, file=stream, unit="mesh", dynamic_ncols=True)

    def begin(self) -> None:
        """Show the empty bar (on a terminal: workers take a moment to start)."""
        if self.bar is not None:
            self.bar.set_postfix_str("starting")

    def update(self, name: str, status: str) -> None:
        """One more mesh done: ``status`` ok, FAILED or skipped."""
        self.done += 1
        self.failed += status == "FAILED"
        if not self.enabled:
            return
        failed = f", {self.failed} failed" if self.failed else ""
        if self.bar is not None:
            self.bar.set_postfix_str(f"{name}: {status}{failed}", refresh=False)
            self.bar.update(1)
            if self.done == self.total:
                self.bar.close()
            return
        filled = int(round(30 * self.done / max(self.total, 1)))
        elapsed = time.perf_counter() - self.start
        bar = f"[{'#' * filled}{'.' * (30 - filled)}] {self.done}/{self.total}{failed} {elapsed:.1f} s"
        self.stream.write(f"{bar} {name}: {status}\n")
        self.stream.flush()


COLUMNS = (
    ("mesh", "mesh"),
    ("status", "status"),
    ("vertices", "vertices"),
    ("convex_regions", "convex"),
    ("concave_regions", "concave"),
    ("convex_curves", "ridges"),
    ("concave_curves", "ravines"),
    ("seconds", "seconds"),
)


def summary_table(outcomes: Sequence[BatchOutcome]) -> list[list[str]]:
    """Header and one row per mesh: name, ok/FAILED/skipped, vertices, convex and concave
    regions, ridges, ravines, seconds (``-`` for a kind not extracted or a failed mesh)."""
    rows = [[title for _, title in COLUMNS]]
    for o in outcomes:
        r = o.row or {}
        cells = [Path(o.mesh).name, o.status]
        for key, _ in COLUMNS[2:]:
            v = r.get(key)
            cells.append("-" if v is None else f"{v:.2f}" if key == "seconds" else str(v))
        rows.append(cells)
    return rows


def write_summary_csv(path: Path, outcomes: Sequence[BatchOutcome]) -> Path:
    """The summary table and each mesh's error as CSV, written atomically."""
    from ..io import atomic_write

    rows = summary_table(outcomes)
    with atomic_write(path, "w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(rows[0] + ["error"])
        for r, o in zip(rows[1:], outcomes):
            writer.writerow(r + [o.error or ""])
    return path


# ---------------------------------------------------------------------------------- batch


def _check_arguments(jobs: int | None, timeout: float | None, connect_timeout: float) -> None:
    if jobs is not None and (not isinstance(jobs, int) or jobs < 1):
        raise ValueError(f"jobs must be a positive integer, got {jobs!r}")
    for name, value in (("timeout", timeout), ("connect_timeout", connect_timeout)):
        if value is not None and not value > 0:
            raise ValueError(f"{name} must be positive, got {value!r}")


def _plan(
    paths: str | os.PathLike[str] | Sequence[str | os.PathLike[str]],
    out: Path,
    options: dict[str, Any],
    key: dict[str, Any],
    run_dir: Path,
    timeout: float | None,
) -> tuple[list[BatchOutcome], list[Task]]:
    """The outcomes of the inputs that name no mesh, and a task per mesh."""
    items = [os.fspath(paths)] if isinstance(paths, (str, os.PathLike)) else [os.fspath(p) for p in paths]
    meshes, missing = expand_inputs(items)
    if not meshes and not missing:
        raise ValueError("paths: no input mesh")
    tasks = [
        Task(i, os.path.abspath(m), os.path.abspath(p), options, key, str(run_dir), timeout)
        for i, (m, p) in enumerate(zip(meshes, unique_prefixes(meshes, out)))
    ]
    return [BatchOutcome(item, error=reason) for item, reason in missing], tasks


def _clean_leftovers(out: Path) -> None:
    """Temporary files and run folders that killed runs left in ``out``."""
    from ..io import remove_temporaries

    with contextlib.suppress(OSError):
        remove_temporaries(out)
    for folder in out.glob(RUN_DIR_PREFIX + "*"):
        shutil.rmtree(folder, ignore_errors=True)


def batch(
    paths: str | os.PathLike[str] | Sequence[str | os.PathLike[str]],
    out: str | os.PathLike[str],
    scheduler: str | None = None,
    *,
    jobs: int | None = None,
    timeout: float | None = None,
    kinds: str | Iterable[str] = ("convex", "concave"),
    preset: str | None = None,
    refine: float | str = "auto",
    repair: bool = True,
    png: bool = False,
    render: Mapping[str, Any] | None = None,
    resume: bool = False,
    progress: bool | TextIO = False,
    connect_timeout: float = CONNECT_TIMEOUT,
    **params: Any,
) -> list[BatchOutcome]:
    """Run :func:`meshlab_featreg.extract` on many meshes and write each one's files into
    ``out`` (``<stem>_features.ply``, the OBJ polylines, ``<stem>_summary.json``, with ``png``
    ``<stem>.png``, and ``<stem>_manifest.json`` last), and ``out/batch_summary.csv``.

    paths: mesh files, folders (their mesh files) and glob patterns; scheduler: the address
    of a Dask scheduler (``"tcp://host:8786"``) to run each mesh as a task on its workers
    (they need this package and the files on a shared filesystem), or None for ``jobs``
    local worker processes (default: the number of cores); timeout: seconds per mesh;
    kinds, preset, refine, repair, params: as for :func:`extract`; render: options of
    :meth:`FeatureResult.render`; resume: skip the meshes whose outputs are complete and
    were made from the same input, options and package version; progress: a progress bar on
    stderr (True) or on the given stream; connect_timeout: seconds to reach the scheduler.

    Returns one :class:`BatchOutcome` per input, in order (the inputs that name no mesh
    first). A mesh that fails (unreadable, refused by a filter, timed out, its worker process
    dead twice) is an outcome with its error; the others go on. Raises ``ValueError`` for bad
    arguments, ``ImportError`` without ``distributed`` for a scheduler, ``ConnectionError``
    or ``RuntimeError`` when the cluster cannot run the batch, all before any mesh runs.
    """
    from ..parameters import _check_kinds, resolve_parameters
    from ..pipeline import check_parameters, check_refine

    _check_arguments(jobs, timeout, connect_timeout)
    refine = check_refine(refine)
    check_parameters(preset, **params)  # a value out of range: once, before any mesh
    out = Path(os.path.abspath(out))
    options = {
        "kinds": _check_kinds(kinds),
        "preset": preset,
        "refine": refine,
        "repair": bool(repair),
        "params": dict(params),
        "png": bool(png),
        "render": dict(render or {}),
    }
    key = options_key(options, resolve_parameters(preset, **params))
    run_dir = out / f"{RUN_DIR_PREFIX}{secrets.token_hex(4)}"
    outcomes, tasks = _plan(paths, out, options, key, run_dir, timeout)
    client = connect(scheduler, connect_timeout) if scheduler else None
    try:
        out.mkdir(parents=True, exist_ok=True)
        if client is not None:
            check_shared(client, out)
        _clean_leftovers(out)
        run_dir.mkdir()
        outcomes += _run(tasks, client, jobs, resume, progress)
    finally:
        if client is not None:
            client.close()
        shutil.rmtree(run_dir, ignore_errors=True)
        _clean_leftovers(out)
    write_summary_csv(out / "batch_summary.csv", outcomes)
    return outcomes


def _run(
    tasks: Sequence[Task], client: Any, jobs: int | None, resume: bool, progress: bool | TextIO
) -> list[BatchOutcome]:
    """Skip the complete meshes (``resume``), run the others, and return every outcome."""
    stream = sys.stderr if progress is True else progress or sys.stderr
    bar = Progress(len(tasks), stream, enabled=bool(progress))
    bar.begin()
    outcomes = [BatchOutcome(t.mesh) for t in tasks]
    todo = []
    for task in tasks:
        row = completed_row(task) if resume else None
        if row is None:
            todo.append(task)
        else:
            outcomes[task.index].row, outcomes[task.index].skipped = row, True
            bar.update(Path(task.mesh).name, "skipped")

    def done(i: int, result: Mapping[str, Any]) -> None:
        outcomes[i].row, outcomes[i].error = result.get("row"), result.get("error")
        bar.update(Path(tasks[i].mesh).name, outcomes[i].status)

    if client is not None:
        run_dask(client, todo, done)
    elif todo:
        run_local(todo, jobs or default_jobs(), lambda i, r: done(todo[i].index, r))
    return outcomes


def default_jobs() -> int:
    """The number of cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)
