"""Campaigns: agents x worlds x seeds, trained in population chunks on joblib workers.

A campaign definition (``sweeps/campaign/*.yaml``) names agents, worlds, episodes per world, and
seeds. Each (agent, world) run is composed from the same config groups as ``nfac-train`` (and a
tuned file where the definition names one), then split into chunks of seeds. A chunk is one
``PopulationRun`` in one worker; joblib runs the chunks on loky processes, on a Dask cluster, or
on Ray. A rerun skips finished chunks and continues the others from their checkpoints; each
agent's results depend only on its seed, so the results equal an uninterrupted campaign's. A
changed config is refused unless ``fresh=true``. No Hydra here: ``nfac-campaign`` is
:mod:`nfac.cli.campaign`.

Each module imports only those above it:

- :mod:`nfac.campaign.worker`: a chunk, its files (``ChunkFiles``), ``run_chunk`` (one job, on
  any backend), the check of a chunk's results
- :mod:`nfac.campaign.spec`: ``Campaign`` and ``define`` (a definition composed into runs)
- :mod:`nfac.campaign.directory`: the directory's lock, checks, resume, growth and provenance;
  a changed config explained in the user's terms
- :mod:`nfac.campaign.backends`: loky, Dask, Ray or this process
- :mod:`nfac.campaign.estimate`: the chunks' order, and their cost projected from a measured
  sample (``nfac.engine.cost``)
- :mod:`nfac.campaign.run`: ``run_campaign``: schedule, execute, log, failures, the bar
"""

from nfac.campaign.backends import BACKENDS, backend, check_runner
from nfac.campaign.directory import check_directory, claimed, explain, growth, prepare
from nfac.campaign.estimate import Projection, estimate
from nfac.campaign.run import run_campaign
from nfac.campaign.spec import Campaign, CampaignError, compose_run, define
from nfac.campaign.worker import (
    Chunk,
    ChunkFiles,
    ChunkResult,
    chunk_problem,
    paths,
    run_chunk,
    seed_text,
)

__all__ = [
    "BACKENDS",
    "Campaign",
    "CampaignError",
    "Chunk",
    "ChunkFiles",
    "ChunkResult",
    "Projection",
    "backend",
    "check_directory",
    "check_runner",
    "chunk_problem",
    "claimed",
    "estimate",
    "compose_run",
    "define",
    "explain",
    "growth",
    "paths",
    "prepare",
    "run_campaign",
    "run_chunk",
    "seed_text",
]
