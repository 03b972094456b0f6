"""Dask worker plugin of the campaign runner (imported only with the Dask backend)."""

from __future__ import annotations

from typing import Any

from distributed import WorkerPlugin

from dp_core.campaign.worker import limit_blas_threads

__all__ = ["BlasThreads"]


class BlasThreads(WorkerPlugin):
    """:func:`dp_core.campaign.worker.limit_blas_threads` on every worker, also those that
    join later: a worker forked from the campaign process inherits its BLAS thread pool
    whatever its nanny put into the environment."""

    name = "dp-campaign-blas-threads"

    def setup(self, worker: Any) -> None:
        limit_blas_threads()
