"""Where a campaign's chunks run: a joblib backend (loky processes, a Dask cluster, Ray, or this
process), entered as a context for the length of the campaign."""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from importlib.util import find_spec

import joblib

from nfac.campaign.spec import CampaignError
from nfac.config import is_int, require

BACKENDS = ("loky", "dask", "ray", "sequential")
# optional backends: the module each needs, and how to install it (pyproject's extras)
NEEDS = {
    "dask": ("distributed", "pip install 'nfac-platform[dask]'"),
    "ray": ("ray", "pip install 'ray[default]'"),
}


def check_backend(name: str, workers: int | None) -> None:
    backends = f"one of {', '.join(BACKENDS)}"
    require(name in BACKENDS, "backend", name, backends, CampaignError)
    if name in NEEDS and find_spec(NEEDS[name][0]) is None:
        raise CampaignError(f"backend={name} needs {NEEDS[name][0]}: {NEEDS[name][1]}")
    ok = workers is None or (is_int(workers) and workers >= 1)
    require(ok, "workers", workers, "an integer >= 1 or null", CampaignError)


def check_runner(name: str, workers: int | None, checkpoint_every: int) -> None:
    """The runner's settings (``run_campaign`` and ``nfac-campaign`` refuse the same)."""
    check_backend(name, workers)
    ok = is_int(checkpoint_every) and checkpoint_every >= 1
    require(ok, "checkpoint_every", checkpoint_every, ">= 1", CampaignError)


@contextlib.contextmanager
def backend(
    name: str, workers: int | None = None, scheduler_address: str | None = None
) -> Iterator[str]:
    """The joblib backend for the chunks; yields a description for the log."""
    check_backend(name, workers)
    n = workers or os.cpu_count() or 1
    if name == "sequential":  # in this process: for debugging
        with joblib.parallel_config(backend="sequential", n_jobs=1):
            yield "in this process"
    elif name == "loky":
        # one BLAS/OpenMP thread per worker process (joblib sets the variables at spawn)
        with joblib.parallel_config(backend="loky", n_jobs=n, inner_max_num_threads=1):
            yield f"loky, {n} processes"
    elif name == "dask":
        with _dask(n, scheduler_address) as where:
            yield where
    else:
        check_backend(name, workers)  # Ray installed
        from ray.util.joblib import register_ray

        register_ray()
        with joblib.parallel_config(backend="ray", n_jobs=-1):
            yield "ray"


@contextlib.contextmanager
def _dask(n: int, scheduler_address: str | None) -> Iterator[str]:
    check_backend("dask", n)  # Dask installed
    from distributed import Client, LocalCluster

    with contextlib.ExitStack() as stack:
        if scheduler_address:
            client = stack.enter_context(Client(scheduler_address))
            where = scheduler_address
        else:  # Dask's nanny starts its workers with OMP/MKL/OpenBLAS threads at 1
            cluster = stack.enter_context(
                LocalCluster(
                    n_workers=n,
                    threads_per_worker=1,
                    processes=True,
                    host="127.0.0.1",
                    dashboard_address=None,
                )
            )
            client = stack.enter_context(Client(cluster))
            where = "a local cluster"
        threads = sum(w["nthreads"] for w in client.scheduler_info()["workers"].values())
        stack.enter_context(joblib.parallel_config(backend="dask", n_jobs=-1))
        yield f"dask on {where}, {threads} worker threads"
