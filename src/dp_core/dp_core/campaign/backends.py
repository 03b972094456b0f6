"""Where the cases run: an embedded process pool or a Dask distributed cluster.

Both call :func:`dp_core.campaign.worker.run_case` and hand each record back the
moment it arrives (``on_result``), so the journal grows as cases finish whatever
the order.

* :class:`LocalPool` - ``concurrent.futures.ProcessPoolExecutor`` (fork on Linux),
  no server; the spec reaches each worker once through the initializer.
* :class:`DaskBackend` - a ``distributed.Client`` to a running scheduler
  (``tcp://HOST:PORT``) or to a ``distributed.LocalCluster`` it starts on
  127.0.0.1; the spec is scattered once to every worker.  A LocalCluster's workers are
  forked (Linux) from this process, which has already imported the simulator and loaded
  its compiled kernels while validating the spec, as the pool's are, and run without
  the statistical profiler and with quieter event-loop monitors
  (:data:`LOCAL_CLUSTER_CONFIG`).
"""

from __future__ import annotations

import contextlib
import logging
import multiprocessing
import os
import sys
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from typing import Any

from dp_core.campaign.spec import CampaignSpec, Case
from dp_core.campaign.worker import init_worker, run_case, run_case_in_pool

__all__ = ["LOCAL_CLUSTER_CONFIG", "Backend", "BackendError", "DaskBackend", "LocalPool"]

OnResult = Callable[[dict[str, Any]], None]

#: Dask settings while a LocalCluster of :class:`DaskBackend` runs (its scheduler, nannies
#: and workers): no sampling profiler in the workers (a thread walking the task's stack
#: every 10 ms), event-loop health checks every second instead of every 20 ms, the
#: memory and system monitors every second and every 5 s.  Each is bookkeeping for
#: the dashboard and for warnings; none changes what or where a case computes.
LOCAL_CLUSTER_CONFIG: dict[str, Any] = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
}


class BackendError(RuntimeError):
    """A backend cannot start (e.g. an unreachable scheduler): one line."""


class Backend:
    """Interface: ``start()``, ``run(spec, cases, on_result)``, ``close()``, ``workers``."""

    name = "backend"
    workers = 0

    def start(self) -> None:
        """Connect or start (raises :class:`BackendError`)."""

    def run(self, spec: CampaignSpec, cases: Sequence[Case], on_result: OnResult) -> None:
        raise NotImplementedError

    def close(self) -> None:
        """Release workers and connections."""

    def __enter__(self) -> Backend:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class LocalPool(Backend):
    """Embedded process pool of ``workers`` processes (default: the core count).

    ``max_pending`` bounds the cases submitted but not finished (a few per worker),
    so a huge campaign is not queued all at once and an interrupt loses little.
    """

    name = "local"

    def __init__(self, workers: int | None = None) -> None:
        self.workers = int(workers or os.cpu_count() or 1)
        if self.workers < 1:
            raise BackendError(f"--workers must be >= 1, got {self.workers}")
        self._pool: ProcessPoolExecutor | None = None

    def run(self, spec: CampaignSpec, cases: Sequence[Case], on_result: OnResult) -> None:
        if not cases:
            return
        method = "fork" if sys.platform.startswith("linux") else "spawn"
        self._pool = ProcessPoolExecutor(
            # a forking pool starts all its processes at once: no more than there are cases
            max_workers=min(self.workers, len(cases)),
            mp_context=multiprocessing.get_context(method),
            initializer=init_worker,
            initargs=(spec,),
        )
        todo = list(cases)[::-1]
        pending: dict[Any, Case] = {}
        max_pending = 4 * self.workers
        try:
            while todo or pending:
                while todo and len(pending) < max_pending:
                    case = todo.pop()
                    pending[self._pool.submit(run_case_in_pool, case)] = case
                done, _ = wait(list(pending), return_when=FIRST_COMPLETED)
                for fut in done:
                    case = pending.pop(fut)
                    exc = fut.exception()
                    if exc is not None:  # the worker process died (not the case raising)
                        raise BackendError(f"worker process failed on case {case.index}: {exc}")
                    on_result(fut.result())
        finally:
            self.close()

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None


class DaskBackend(Backend):
    """Dask distributed: a scheduler at ``address``, or a LocalCluster on 127.0.0.1.

    Parameters
    ----------
    address : str or None
        ``tcp://HOST:PORT`` of a running ``dask scheduler``; None starts a
        ``distributed.LocalCluster`` of ``workers`` single-threaded processes.
    workers : int or None
        LocalCluster size (default: the core count).
    connect_timeout : float
        Seconds to wait for the scheduler before giving up.
    worker_timeout : float
        Seconds to wait for the scheduler's first worker.
    """

    name = "dask"

    def __init__(
        self,
        address: str | None = None,
        workers: int | None = None,
        connect_timeout: float = 5.0,
        worker_timeout: float = 60.0,
    ):
        self.address = address
        self.worker_timeout = worker_timeout
        self.workers = int(workers or os.cpu_count() or 1)
        self.connect_timeout = connect_timeout
        self.client: Any = None
        self.cluster: Any = None
        self._config = contextlib.ExitStack()

    def start(self) -> None:
        os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        # distributed logs connection retries as multi-line warnings: one line is ours
        for name in ("distributed", "distributed.client", "distributed.comm", "distributed.core"):
            logging.getLogger(name).setLevel(logging.CRITICAL)
        try:
            import dask
            from distributed import Client, LocalCluster
        except ImportError as exc:  # pragma: no cover - distributed is a pinned dependency
            raise BackendError(f"Dask backend needs the 'distributed' package: {exc}") from None
        try:
            if self.address is None:
                self._config.enter_context(dask.config.set(_local_cluster_config()))
                self.cluster = LocalCluster(
                    n_workers=self.workers,
                    threads_per_worker=1,
                    processes=True,
                    host="127.0.0.1",
                    dashboard_address=None,
                    silence_logs=logging.ERROR,
                )
                self.client = Client(self.cluster, timeout=f"{self.connect_timeout}s")
            else:
                self.client = Client(self.address, timeout=f"{self.connect_timeout}s")
        except Exception as exc:
            self.close()
            where = self.address or "LocalCluster"
            msg = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise BackendError(f"cannot reach the Dask scheduler at {where}: {msg}") from None
        try:
            self.client.wait_for_workers(1, timeout=self.worker_timeout)
        except Exception:
            self.close()
            raise BackendError(
                f"the Dask scheduler at {self.address} has no workers after {self.worker_timeout:g} s"
            ) from None
        self.workers = len(self.client.nthreads())
        from dp_core.campaign.dask_plugin import BlasThreads

        try:
            self.client.register_plugin(BlasThreads())
        except Exception as exc:  # e.g. a worker whose environment names a bad thread count
            self.close()
            msg = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise BackendError(f"cannot set up the Dask workers: {msg}") from None

    def run(self, spec: CampaignSpec, cases: Sequence[Case], on_result: OnResult) -> None:
        from distributed import as_completed

        if not cases:
            return
        spec_f = self.client.scatter(spec, broadcast=True)  # sent once to every worker
        futures = [
            self.client.submit(run_case, spec_f, c, pure=False, key=f"case-{c.case_id}-{c.index}")
            for c in cases
        ]
        try:
            for fut in as_completed(futures):
                if fut.status == "error":
                    exc = fut.exception()
                    raise BackendError(f"Dask task {fut.key} failed outside the case: {exc}")
                on_result(fut.result())
                fut.release()
        finally:
            for fut in futures:
                with contextlib.suppress(Exception):
                    fut.cancel()

    def close(self) -> None:
        if self.client is not None:
            with contextlib.suppress(Exception):
                self.client.close(timeout=5)
            self.client = None
        if self.cluster is not None:
            with contextlib.suppress(Exception):
                self.cluster.close(timeout=10)
            self.cluster = None
        self._config.close()


def _local_cluster_config() -> dict[str, Any]:
    """:data:`LOCAL_CLUSTER_CONFIG`, with workers forked rather than spawned on Linux.

    A spawned worker imports the simulator and loads every compiled kernel before its
    first case; a forked one starts with them, as a pool worker does.
    """
    cfg = dict(LOCAL_CLUSTER_CONFIG)
    if sys.platform.startswith("linux"):
        cfg["distributed.worker.multiprocessing-method"] = "fork"
    return cfg
