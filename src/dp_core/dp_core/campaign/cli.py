"""``dp-campaign SPEC.yaml --out DIR [--workers N] [--scheduler ADDR | --cluster local]``,
or ``dp-campaign SPEC.yaml [--out DIR] --dry-run`` to see what it would run.

Exit status: 0 every case ran (or the dry run's plan printed); 2 bad input (spec,
scheduler, results folder: one line on stderr, nothing started); ``10 + n`` when ``n``
cases failed (capped at 127), their errors in results.csv and report.md; 130
interrupted (resume with the same command).
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from dp_core.config import ConfigError

__all__ = ["FAILED_BASE", "main"]

#: exit status base of a campaign with failed cases (status = FAILED_BASE + failed, <= 127)
FAILED_BASE = 10


def failed_status(failed: int) -> int:
    """Exit status of a campaign with ``failed`` failed cases."""
    return 0 if failed == 0 else min(FAILED_BASE + failed, 127)


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``dp-campaign`` (and ``python -m dp_core.campaign``)."""
    p = argparse.ArgumentParser(
        prog="dp-campaign",
        description="Run a campaign of batch simulations (seeds x a grid of scenario values).",
    )
    p.add_argument("spec", type=Path, help="campaign spec (YAML)")
    p.add_argument("--out", type=Path, default=None, help="results folder (resumed if it exists)")
    p.add_argument(
        "--dry-run",
        action="store_true",
        help="check the spec and print the cases, run lengths and the results folder's state; run nothing",
    )
    p.add_argument(
        "--workers", type=int, default=None, help="local pool / LocalCluster size (default: cores)"
    )
    g = p.add_mutually_exclusive_group()
    g.add_argument("--scheduler", default=None, help="Dask scheduler address, tcp://HOST:PORT")
    g.add_argument(
        "--cluster", choices=["local"], default=None, help="start a Dask LocalCluster on 127.0.0.1"
    )
    p.add_argument(
        "--connect-timeout", type=float, default=5.0, help="seconds to wait for the scheduler (default 5)"
    )
    a = p.parse_args(argv)
    if a.out is None and not a.dry_run:
        p.error("the following arguments are required: --out (or give --dry-run)")
    if a.workers is not None and a.workers < 1:
        p.error(f"--workers must be >= 1, got {a.workers}")
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")

    from dp_core.campaign.backends import BackendError, DaskBackend, LocalPool
    from dp_core.campaign.runner import CampaignError, cases_left, check_out_dir, run_campaign
    from dp_core.campaign.spec import load_spec
    from dp_core.campaign.worker import blas_thread_count

    try:
        blas_thread_count(os.environ)  # the workers' BLAS threads (dp_core.campaign.worker)
    except ValueError as exc:
        print(f"error: environment: {exc}", file=sys.stderr)
        return 2
    try:
        spec = load_spec(a.spec)
        if a.dry_run:
            from dp_core.campaign.plan import describe

            # the pool's size (a --scheduler cluster's is unknown here: no estimate)
            size = None if a.scheduler is not None else a.workers or os.cpu_count() or 1
            print(describe(spec, a.out, workers=size))
            print("nothing run (--dry-run)")
            return 0
        check_out_dir(spec, a.out)
    except (ConfigError, CampaignError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if a.scheduler is not None:
        backend = DaskBackend(a.scheduler, connect_timeout=a.connect_timeout)
    elif a.cluster == "local":
        # a LocalCluster starts all its workers at once: no more than there are cases left
        size = min(a.workers or os.cpu_count() or 1, max(1, cases_left(spec, a.out)[0]))
        backend = DaskBackend(None, workers=size, connect_timeout=max(a.connect_timeout, 30.0))
    else:
        backend = LocalPool(a.workers)
    try:
        backend.start()
    except BackendError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    n = len(spec.cases())
    print(
        f"campaign {spec.name}: {n} cases ({len(spec.seeds)} seeds x {n // len(spec.seeds)} grid points) "
        f"on {backend.name} with {backend.workers} workers -> {a.out}",
        file=sys.stderr,
        flush=True,
    )
    try:
        summary = run_campaign(spec, a.out, backend)
    except KeyboardInterrupt:
        print(
            "interrupted: finished cases are in the journal; run the same command to resume", file=sys.stderr
        )
        return 130
    except (BackendError, CampaignError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    finally:
        backend.close()
    print(
        f"campaign {spec.name}: {summary.cases} cases "
        f"({summary.resumed} from the journal, {summary.ran} run now), "
        f"{summary.failed} failed, {summary.wall_s:.1f} s; results in {summary.out_dir}",
        file=sys.stderr,
    )
    return failed_status(summary.failed)


if __name__ == "__main__":
    sys.exit(main())
