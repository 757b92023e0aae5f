"""The compiled fit kernel (nfac/engine/kernel.py) against the torch path, and the engine's
promises on it: a seed alone equals it inside a population bit for bit, on any number of
threads; runs pickle without compiled objects and resume; the torch path stays available."""

import itertools
import pickle
from fractions import Fraction

import numpy as np
import pytest
import torch

from nfac.config import compose
from nfac.engine import fit as fit_module
from nfac.engine import kernel
from nfac.engine.fit import Fitting, outputs, resolve_backend
from nfac.engine.kernel import AVAILABLE
from nfac.engine.nets import MLP
from nfac.engine.population import PopulationRun
from tests.conftest import same_results

needs_numba = pytest.mark.skipif(not AVAILABLE, reason="numba is not installed")

COMBOS = list(
    itertools.product([False, True], [False, True], ["squared", "tanh"], ["irprop-", "fann"])
)


def fitting(backend, squash, lecun, clip, error, rule, epochs, n=3, width=37, seed=0, only=None):
    net = MLP(4, 5 if squash else 25, 1, squash_output=squash, lecun=lecun, clip_derivative=clip)
    rng = np.random.default_rng(seed)
    theta = torch.stack([net.init(rng, 0.5) for _ in range(n)])
    f = Fitting(net, n, 64, 0.0, epochs, error, rule, fann_convergence=True, backend=backend)
    x = torch.from_numpy(rng.normal(size=(n, width, 4)))
    y = torch.from_numpy(rng.uniform(-0.9, 0.9, size=(n, width, 1)))
    mask = torch.from_numpy((rng.uniform(size=(n, width, 1)) < 0.8).astype(float))
    lengths = np.array([width - 5 * k for k in range(n)])  # datasets of different lengths
    mask[torch.arange(width)[None, :] >= torch.from_numpy(lengths)[:, None]] = 0.0
    k = np.arange(n) if only is None else np.asarray(only)
    f.start(k, x[k], y[k], mask[k], lengths[k])
    return f, theta


def fit_to_end(f, theta):
    while f.active.any():
        f.epoch(theta)
    return theta


# the kernel's two layouts, each forced on every dataset: samples in the SIMD lanes, or hidden
# units (``_epoch_units``, which the default picks for short datasets of wide networks only)
LAYOUTS = {"samples": (0, 16), "units": (10**6, 0)}


@pytest.fixture(params=list(LAYOUTS))
def layout(request, monkeypatch):
    below, min_units = LAYOUTS[request.param]
    monkeypatch.setattr(kernel, "LANES_BELOW", below)
    monkeypatch.setattr(kernel, "LANES_MIN_UNITS", min_units)
    return request.param


@needs_numba
@pytest.mark.parametrize("squash,clip,error,rule", COMBOS)
@pytest.mark.parametrize("lecun", [False, True])
def test_kernel_fits_match_the_torch_path(squash, clip, error, rule, lecun, layout):
    """Every switch, either layout: the same epochs, MSE within 1e-13 relative, parameters and
    Rprop state within 1e-12 after 30 epochs (sums in another order; the kernel's own exp)."""
    runs = {}
    for backend in ("torch", "numba"):
        f, theta = fitting(backend, squash, lecun, clip, error, rule, 30)
        runs[backend] = (fit_to_end(f, theta), f)
    (t_theta, t_fit), (n_theta, n_fit) = runs["torch"], runs["numba"]
    np.testing.assert_array_equal(t_fit.epochs, n_fit.epochs)
    np.testing.assert_allclose(n_fit.mse, t_fit.mse, rtol=1e-13, atol=1e-15)
    torch.testing.assert_close(n_theta, t_theta, rtol=0, atol=1e-12)
    torch.testing.assert_close(n_fit.rprop.step, t_fit.rprop.step, rtol=0, atol=1e-12)


@needs_numba
@pytest.mark.parametrize("squash,lecun", [(False, False), (True, False), (False, True)])
def test_kernel_outputs_match_the_torch_forward(squash, lecun):
    net = MLP(4, 25, 1, squash_output=squash, lecun=lecun)
    rng = np.random.default_rng(3)
    theta = torch.stack([net.init(rng, 2.0) for _ in range(5)])
    x = torch.from_numpy(rng.normal(size=(2, 9, 4)) * 3)
    idx = np.array([4, 1])
    ours = outputs(net, theta, idx, x, "numba")
    torch.testing.assert_close(ours, net.output(theta[idx], x), rtol=1e-12, atol=1e-13)


@needs_numba
def test_the_kernel_keeps_fanns_stopping_rules():
    """Below-tolerance stops from the third epoch, and the cap allows one more epoch."""
    f, theta = fitting("numba", True, False, True, "tanh", "fann", 5)
    f.tolerance = 1e3  # every MSE is below it
    fit_to_end(f, theta)
    assert (f.epochs == 3).all()
    f, theta = fitting("numba", True, False, True, "tanh", "fann", 5)
    fit_to_end(f, theta)
    assert (f.epochs == 6).all()


@needs_numba
def test_the_layouts_are_the_same_fit_in_other_orders(monkeypatch):
    """Short datasets of wide networks take the hidden-unit layout by default (the lengths here,
    48, 43 and 38, straddle LANES_BELOW); forced either way, the fits agree but for the order of
    sums."""
    assert kernel.LANES_BELOW == 44
    runs = []
    for below in (kernel.LANES_BELOW, 0, 10**6):
        monkeypatch.setattr(kernel, "LANES_BELOW", below)
        f, theta = fitting("numba", False, True, True, "tanh", "fann", 300, width=48)
        runs.append((fit_to_end(f, theta), f))
    for theta, f in runs[1:]:
        np.testing.assert_array_equal(f.epochs, runs[0][1].epochs)
        np.testing.assert_allclose(f.mse, runs[0][1].mse, rtol=1e-12)
        torch.testing.assert_close(theta, runs[0][0], rtol=0, atol=1e-10)


@needs_numba
def test_a_fit_does_not_depend_on_the_other_agents_or_the_threads(layout):
    args = ("numba", False, False, True, "tanh", "fann", 200)
    alone, theta_alone = fitting(*args, n=6, seed=4, only=[2])
    fit_to_end(alone, theta_alone)
    for threads in (1, 2):
        many, theta = fitting(*args, n=6, seed=4)
        while many.active.any():
            many.epoch(theta, threads=threads)
        assert torch.equal(theta[2], theta_alone[2])
        assert many.epochs[2] == alone.epochs[2] and many.mse[2] == alone.mse[2]
        assert torch.equal(many.rprop.step[2], alone.rprop.step[2])


BASE = [
    "preset=original",
    "episodes=3",
    "progress=false",
    "agent.decision_each=10",
    "agent.actor_epochs=200",
    "agent.critic_epochs=200",
    "agent.fitted_iterations=6",
    "agent.fit_backend=numba",
]


@needs_numba
@pytest.mark.parametrize("world", ["acrobot", "cartpole"])
def test_a_seed_alone_equals_it_in_a_population_bit_for_bit(world):
    together = PopulationRun(compose("nfac", world, *BASE, "seed=5", "population=4", "threads=2"))
    alone = PopulationRun(compose("nfac", world, *BASE, "seed=7", "population=1"))
    df = together.run()
    same_results(df[df.seed == 7], alone.run())
    assert torch.equal(together.agent.theta_actor[2], alone.agent.theta_actor[0])
    assert torch.equal(together.agent.theta_critic[2], alone.agent.theta_critic[0])


@needs_numba
@pytest.mark.parametrize("world", ["acrobot", "cartpole"])
def test_a_cacla_seed_alone_equals_it_in_a_population_bit_for_bit(world):
    """CACLA's compiled decisions (agent.fit_backend=numba), as preset=original runs them."""
    case = ("preset=original", "episodes=6", "agent.fit_backend=numba")
    together = PopulationRun(compose("cacla", world, *case, "seed=5", "population=4"))
    alone = PopulationRun(compose("cacla", world, *case, "seed=7", "population=1"))
    df = together.run()
    same_results(df[df.seed == 7], alone.run())
    assert torch.equal(together.agent.theta_actor[2], alone.agent.theta_actor[0])
    assert torch.equal(together.agent.theta_critic[2], alone.agent.theta_critic[0])


@needs_numba
def test_a_run_pickles_without_compiled_objects_and_resumes_identically():
    whole = PopulationRun(compose("nfac", "cartpole", *BASE, "seed=1", "population=3")).run()
    run = PopulationRun(compose("nfac", "cartpole", *BASE, "seed=1", "population=3"))
    run.run(until=1)
    state = pickle.dumps(run)
    assert b"numba.core" not in state and b"Dispatcher" not in state and b"concurrent" not in state
    same_results(pickle.loads(state).run(), whole)


@needs_numba
def test_a_run_can_switch_paths_between_episodes():
    """A checkpoint written on one path resumes on the other (same state, same arrays)."""
    run = PopulationRun(compose("nfac", "acrobot", *BASE, "seed=2", "population=2"))
    run.run(until=1)
    run.cfg.agent.fit_backend = "torch"
    run.run(until=2)
    run.cfg.agent.fit_backend = "numba"
    df = run.run()
    assert len(df) == 6 and not df.diverged.any()


def test_the_torch_path_is_used_when_asked_or_when_the_kernel_is_missing(monkeypatch):
    assert resolve_backend("torch") == "torch"
    monkeypatch.setattr(fit_module, "_KERNEL_OK", [False])
    assert resolve_backend("auto") == "torch"
    f, theta = fitting("auto", True, False, False, "squared", "irprop-", 5)
    f.epoch(theta)
    assert f.active.any() and (f.epochs == 1).all()  # one epoch per call: the torch path


@needs_numba
def test_every_compiled_function_lives_in_one_module():
    """numba's cache checks only the file a function is defined in: a cached function calling
    compiled code from another file would keep running the old code after that file changes."""
    import importlib
    import pkgutil

    import numba.core.registry

    import nfac

    homes = {}
    for info in pkgutil.walk_packages(nfac.__path__, "nfac."):
        module = importlib.import_module(info.name)
        for name, value in vars(module).items():
            if isinstance(value, numba.core.registry.CPUDispatcher):
                homes[name] = value.py_func.__module__
    assert "fit_agents" in homes and "_sigmoid" in homes
    assert set(homes.values()) == {"nfac.engine.compiled"}, homes


@needs_numba
def test_the_kernels_log_is_within_two_ulp_over_the_tanh_errors_range():
    """FANN's tanh error takes log((1 + d) / (1 - d)), |d| < 0.9999999: arguments in [5e-8, 2e7]."""
    from nfac.engine.compiled import _log

    rng = np.random.default_rng(0)
    v = np.exp(rng.uniform(np.log(5e-8), np.log(2e7), size=100_000))
    v = np.concatenate([v, [1.0, 2.0, 0.5, np.sqrt(2.0), np.nextafter(np.sqrt(2.0), 2.0)]])
    out = v.copy()
    _log(out, np.zeros_like(v), len(v))
    ref = np.log(v)
    assert out[-5] == 0.0  # log(1) exactly
    assert np.all(np.abs(out - ref) <= 2 * np.spacing(np.abs(ref)))


def _fma(a: float, b: float, c: float) -> float:
    """a * b + c rounded once, in exact rational arithmetic (float() rounds to nearest)."""
    return float(Fraction(a) * Fraction(b) + Fraction(c))


def _ordered_sum(a, n, b=None, pairs=True):
    """The order ``nfac.engine.compiled._sum16`` and ``_dot16`` document, one term at a time:
    16 partial sums of the terms t mod 16 up to the last multiple of 16, combined lane by lane
    ((c[k] + c[4 + k]) + (c[8 + k] + c[12 + k]), or in a chain) and across lanes ((v0 + v2) + (v1
    + v3)); then 4 partial sums of the terms t mod 4 from that sum; then the rest in order."""
    term = (lambda t, acc: _fma(a[t], b[t], acc)) if b is not None else (lambda t, acc: acc + a[t])
    m, s = n - n % 16, 0.0
    if m:
        c = [0.0] * 16
        for t in range(m):
            c[t % 16] = term(t, c[t % 16])
        if pairs:
            v = [(c[k] + c[4 + k]) + (c[8 + k] + c[12 + k]) for k in range(4)]
        else:
            v = [((c[k] + c[4 + k]) + c[8 + k]) + c[12 + k] for k in range(4)]
        s = (v[0] + v[2]) + (v[1] + v[3])
    m4 = n - n % 4
    if m4 > m:
        e = [s, 0.0, 0.0, 0.0]
        for t in range(m, m4):
            e[t % 4] = term(t, e[t % 4])
        s, m = (e[0] + e[2]) + (e[1] + e[3]), m4
    for t in range(m, n):
        s = term(t, s)
    return s


@needs_numba
def test_the_fits_sum_in_the_order_they_document():
    """The fits' sums run in an order written out in the kernel, not one LLVM picks: bit for bit
    that of an independent model of it, at every length (sums of mixed signs and magnitudes,
    where another order differs in the last bits)."""
    from nfac.engine.compiled import _dot16, _sum16

    rng = np.random.default_rng(0)
    a = rng.normal(size=80) * 10.0 ** rng.integers(-3, 4, size=80)
    b = rng.normal(size=80)
    for n in range(71):
        assert _sum16(a, 0, n) == _ordered_sum(a, n), n
        assert _sum16(a, 0, n, False) == _ordered_sum(a, n, pairs=False), n
        assert _dot16(a, b, n) == _ordered_sum(a, n, b), n
    assert _ordered_sum(a, 40) != sum(a[:40])  # (the order matters on these numbers)


@needs_numba
@pytest.mark.parametrize("opts", [0, kernel.SQUASH, kernel.LECUN, kernel.SQUASH | kernel.LECUN])
def test_the_fits_forward_pass_is_the_scalar_passes_bit_for_bit(opts):
    """The fits' forward pass (``forward_agents``, 4 lanes at a time) gives what the scalar
    ``_forward`` (CACLA's, and the previous kernel's) gives, bit for bit, on any number of
    samples: 1 when acting, datasets of any length, 4 inputs or others."""
    from nfac.engine.compiled import _forward, forward_agents

    rng = np.random.default_rng(1)
    for ni, nh, n in [(4, 5, 1), (4, 20, 13), (6, 5, 8), (4, 25, 37), (3, 7, 100), (4, 5, 2)]:
        d = ni * nh + 2 * nh + 1
        theta = rng.uniform(-2, 2, size=(3, d))
        x = rng.normal(size=(2, n, ni)) * 3
        out = np.zeros((2, n, 1))
        forward_agents(np.array([2, 0]), x, np.array([n, n]), theta, out, ni, nh, opts)
        for q, p in enumerate([2, 0]):
            want = _forward(np.ascontiguousarray(x[q].T), n, theta[p], ni, nh, opts,
                            np.zeros((3 * nh + 4) * n))[1]  # fmt: skip
            np.testing.assert_array_equal(out[q, :, 0], want)


_CACHED_FITS = """
import hashlib, sys
import numpy as np
from nfac.engine import compiled as c
rng = np.random.default_rng(3)
digest = hashlib.sha256()
for ni, nh, n, opts, lanes in [(4, 20, 1, 28, 0), (4, 20, 30, 28, 44), (4, 5, 13, 29, 0),
                               (6, 20, 60, 30, 0), (4, 25, 9, 14, 44), (6, 5, 8, 31, 0)]:
    d = ni * nh + 2 * nh + 1
    x, y = rng.normal(size=(1, n, ni)), rng.uniform(-1, 1, size=(1, n, 1))
    theta, step = rng.uniform(-0.5, 0.5, size=(1, d)), np.full((1, d), 0.1)
    prev, mse = np.zeros((1, d)), np.full(1, np.nan)
    for e in range(1, 31):  # one epoch per call: every epoch's MSE
        c.fit_agents(np.array([0]), x, y, np.ones((1, n, 1)), np.array([n]), np.array([n]),
                     theta, step, prev, np.full(1, e - 1), mse, np.zeros(1, np.int64),
                     np.zeros(1, bool), ni, nh, 1, opts, 1.0, 0.0, 0, e, lanes)
        digest.update(mse.tobytes())
    digest.update(theta.tobytes())
print(digest.hexdigest(), c.fit_agents.stats.cache_hits.total())
"""


@needs_numba
@pytest.mark.slow
def test_a_fit_is_the_same_compiled_or_loaded_from_numbas_cache(tmp_path):
    """The previous kernel's fits came out other in the last bits when ``fit_agents`` was loaded
    from numba's cache than when compiled in the process (LLVM re-optimised the passes it had
    linked in, reassociating sums). Compiled in one process, loaded from the cache in the next,
    this kernel's fits are the same, epoch by epoch."""
    import os
    import subprocess
    import sys

    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    runs = [
        subprocess.run(
            [sys.executable, "-c", _CACHED_FITS],
            env=env,
            capture_output=True,
            text=True,
            check=True,
        ).stdout.split()  # fmt: skip
        for _ in range(2)
    ]
    assert runs[0][1] == "0" and runs[1][1] != "0"  # compiled, then loaded from the cache
    assert runs[0][0] == runs[1][0]
