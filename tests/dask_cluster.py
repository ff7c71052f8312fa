"""A real Dask cluster on this machine for the tests and the batch benchmark: one ``dask
scheduler`` and N ``dask worker`` processes (one thread each, with a nanny that restarts a
killed worker) on 127.0.0.1 and free ports, each started in a process group of its own so that
:meth:`DaskCluster.stop` kills everything it started, restarted workers included."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def free_port() -> int:
    """A TCP port of 127.0.0.1 that nothing listens on (at the time of the call)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def kill_group(process: subprocess.Popen) -> None:
    """SIGKILL the process group that ``process`` leads (it was started in a new session)."""
    try:
        os.killpg(process.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
    try:
        process.wait(timeout=10)
    except subprocess.TimeoutExpired:
        pass


class DaskCluster:
    """``with DaskCluster(workers=2) as cluster: ... cluster.address ...``"""

    def __init__(self, workers: int = 2, logs: Path | None = None, env: dict | None = None):
        self.workers = workers
        self.logs = Path(logs or tempfile.mkdtemp(prefix="dask-logs-"))
        self.logs.mkdir(parents=True, exist_ok=True)
        self.env = {**os.environ, **(env or {})}
        self.address = f"tcp://127.0.0.1:{free_port()}"
        self.processes: list[subprocess.Popen] = []
        dask = Path(sys.executable).parent / "dask"
        self.command = [str(dask)] if dask.is_file() else [sys.executable, "-m", "dask"]

    def _start(self, name: str, args: list[str]) -> None:
        log = open(self.logs / f"{name}.log", "wb")
        try:
            self.processes.append(
                subprocess.Popen(
                    self.command + args,
                    stdout=log,
                    stderr=subprocess.STDOUT,
                    stdin=subprocess.DEVNULL,
                    env=self.env,
                    cwd=self.logs,
                    start_new_session=True,
                )
            )
        finally:
            log.close()

    def start(self, timeout: float = 90) -> DaskCluster:
        """Start the scheduler and the workers; return when every worker is connected."""
        port = self.address.rsplit(":", 1)[1]
        # The scheduler's HTTP server (health, metrics) on a free port too, not on 8787.
        self._start(
            "scheduler",
            [
                "scheduler",
                "--host",
                "127.0.0.1",
                "--port",
                port,
                "--no-dashboard",
                "--dashboard-address",
                "127.0.0.1:0",
            ],
        )
        for i in range(self.workers):
            self._start(
                f"worker{i}",
                [
                    "worker",
                    self.address,
                    "--nthreads",
                    "1",
                    "--nworkers",
                    "1",
                    "--host",
                    "127.0.0.1",
                    "--no-dashboard",
                    "--death-timeout",
                    "60",
                    "--name",
                    f"worker{i}",
                    "--local-directory",
                    str(self.logs / f"worker{i}"),
                ],
            )
        self.wait_for_workers(self.workers, timeout)
        return self

    def wait_for_workers(self, n: int | None = None, timeout: float = 90) -> None:
        """Return when ``n`` (default: all) workers are connected; RuntimeError with the logs'
        ends after ``timeout`` seconds."""
        from distributed import Client

        n = self.workers if n is None else n
        deadline = time.monotonic() + timeout
        try:
            with Client(self.address, timeout=timeout, set_as_default=False) as client:
                while len(client.nthreads()) < n:
                    if time.monotonic() > deadline:
                        raise TimeoutError(f"fewer than {n} workers after {timeout:g} s")
                    time.sleep(0.1)
        except (OSError, TimeoutError) as e:
            tails = "\n".join(
                f"--- {p.name}\n{p.read_text(errors='replace')[-1500:]}"
                for p in sorted(self.logs.glob("*.log"))
            )
            raise RuntimeError(f"Dask cluster at {self.address}: {e}\n{tails}") from None

    def stop(self) -> None:
        """Kill every process group started (scheduler, nannies, workers)."""
        for process in reversed(self.processes):
            kill_group(process)
        self.processes.clear()

    def __enter__(self) -> DaskCluster:
        try:
            return self.start()
        except BaseException:
            self.stop()
            raise

    def __exit__(self, *exc: object) -> None:
        self.stop()
