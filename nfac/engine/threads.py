"""One compute thread per worker process: populations are parallel over agents, a campaign's
workers over chunks, a study's workers over trials; threads inside each would fight for the same
cores."""

from __future__ import annotations

import os


def limit_threads() -> None:
    """One thread in this process. The environment variables reach libraries that start later;
    torch is capped directly (and again by ``PopulationRun.run`` from ``cfg.threads``)."""
    for var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
        os.environ[var] = "1"
    import torch

    torch.set_num_threads(1)
