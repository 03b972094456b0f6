"""What a worker process does with one case (the same function on every backend).

Shared set-up: the spec reaches a worker once (the pool's initializer, or one Dask
scattered copy per worker); each worker keeps the validated :class:`Scenario` of
every grid combination it has met (the parsed YAML and parameter files) in a small
per-process cache keyed by the campaign fingerprint and the combination, so a case
only re-seeds and builds its run.

Determinism: a case's result depends on the scenario, the grid values and its seed
only (every random stream of a run derives from the scenario seed), never on the
worker, the backend or the order of completion.

One BLAS thread per worker: a case is single-threaded and a campaign runs one worker per
core, so a BLAS library's own threads only spin against the other workers. Dask's nanny
asks for the same through ``OPENBLAS_NUM_THREADS`` and friends, which a worker forked
from a process that has loaded numpy never reads; :func:`limit_blas_threads` applies the
count those variables give (1 when none is set) on either backend.
"""

from __future__ import annotations

import ctypes
import dataclasses
import os
import resource
import signal
import sys
import time
import traceback
from collections import OrderedDict
from collections.abc import Mapping
from typing import Any

from dp_core.campaign.spec import TIMING_KEYS, CampaignSpec, Case

__all__ = ["blas_thread_count", "init_worker", "limit_blas_threads", "run_case", "run_case_in_pool"]

_CACHE_SIZE = 16
_SCENARIOS: OrderedDict[tuple, Any] = OrderedDict()
_SPEC: CampaignSpec | None = None
_THREAD_VARS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def _scenario(spec: CampaignSpec, values: tuple[Any, ...]) -> Any:
    """The validated scenario of one grid combination (cached per process)."""
    from dp_core.simulate import Scenario

    overrides = spec.overrides(values)
    key = (spec.fingerprint, overrides)
    sc = _SCENARIOS.get(key)
    if sc is None:
        sc = Scenario.load(spec.scenario_path, spec.scenario_mapping(overrides))
        _SCENARIOS[key] = sc
        while len(_SCENARIOS) > _CACHE_SIZE:
            _SCENARIOS.popitem(last=False)
    else:
        _SCENARIOS.move_to_end(key)
    return sc


def _one_line(exc: BaseException) -> str:
    text = f"{type(exc).__name__}: {exc}".strip().splitlines()
    return text[0] if text else type(exc).__name__


def run_case(spec: CampaignSpec, case: Case) -> dict[str, Any]:
    """Run one case and return its journal record (never raises for a failing case).

    Returns
    -------
    dict
        ``case_id, index, seed, values, status ("ok" | "failed"), metrics, wall_s,
        cpu_s, error, worker (pid), maxrss_mb`` (the worker's peak resident memory so far).
    """
    from dp_core.metrics import EVALUATED, evaluate
    from dp_core.simulate import simulate

    t0, c0 = time.perf_counter(), time.process_time()
    rec: dict[str, Any] = {
        "case_id": case.case_id,
        "index": case.index,
        "seed": case.seed,
        "values": list(case.values),
        "status": "ok",
        "metrics": {},
        "error": "",
    }
    try:
        sc = dataclasses.replace(_scenario(spec, case.values), seed=case.seed)
        result = simulate(sc, duration=spec.duration, record=EVALUATED)
        metrics = evaluate(result)
        rec["metrics"] = {k: float(v) for k, v in metrics.items() if k not in TIMING_KEYS}
    except Exception as exc:  # a failing case is a result, not the end of the campaign
        rec["status"] = "failed"
        rec["error"] = _one_line(exc)
        rec["traceback_tail"] = traceback.format_exc().strip().splitlines()[-3:]
    rec["wall_s"] = time.perf_counter() - t0
    rec["cpu_s"] = time.process_time() - c0
    rec["worker"] = os.getpid()
    rec["maxrss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    return rec


def _die_with_parent() -> None:
    """Linux: have the kernel stop this worker when the campaign process dies (even by SIGKILL).

    A forked pool worker holds the task pipe open itself, so it would otherwise wait
    for work forever once its parent is gone.
    """
    if not sys.platform.startswith("linux"):
        return
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGTERM, 0, 0, 0)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        return
    if os.getppid() == 1:  # the parent died before prctl took effect
        os._exit(1)


def init_worker(spec: CampaignSpec) -> None:
    """Process-pool initializer: keep the campaign's spec in this worker."""
    global _SPEC
    _SPEC = spec
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    _die_with_parent()
    limit_blas_threads()


def blas_thread_count(environ: Mapping[str, str]) -> int:
    """BLAS/OpenMP threads per worker: the first of ``OPENBLAS_NUM_THREADS``,
    ``OMP_NUM_THREADS``, ``MKL_NUM_THREADS`` set in ``environ`` (the user's choice, or a
    Dask nanny's 1), else 1.

    Raises
    ------
    ValueError
        A set variable that is not an integer >= 1.
    """
    for var in _THREAD_VARS:
        if var in environ:
            raw = environ[var].strip()
            if not raw.isdigit() or int(raw) < 1:
                raise ValueError(f"{var}={environ[var]!r}: a thread count must be an integer >= 1")
            return int(raw)
    return 1


def limit_blas_threads() -> int:
    """Set this process's BLAS/OpenMP pools to :func:`blas_thread_count` of its
    environment; returns the count."""
    from threadpoolctl import threadpool_limits

    n = blas_thread_count(os.environ)
    threadpool_limits(limits=n)
    return n


def run_case_in_pool(case: Case) -> dict[str, Any]:
    """:func:`run_case` with the spec the initializer stored."""
    if _SPEC is None:
        raise RuntimeError("worker not initialised (init_worker)")
    return run_case(_SPEC, case)
