"""Campaigns: many batch runs (seeds x a grid of scenario values) on a local pool or Dask.

``dp-campaign SPEC.yaml --out DIR`` (:mod:`dp_core.campaign.cli`); the spec format is
in :mod:`dp_core.campaign.spec`, how to run one in ``docs/campaigns.md``.
"""

from dp_core.campaign.backends import BackendError, DaskBackend, LocalPool
from dp_core.campaign.journal import Journal
from dp_core.campaign.runner import CampaignError, CampaignSummary, run_campaign
from dp_core.campaign.spec import CampaignSpec, Case, GridAxis, load_spec

__all__ = [
    "BackendError",
    "CampaignError",
    "CampaignSpec",
    "CampaignSummary",
    "Case",
    "DaskBackend",
    "GridAxis",
    "Journal",
    "LocalPool",
    "load_spec",
    "run_campaign",
]
