"""The compiled fit kernel (nfac/engine/kernel.py) against the torch path, and the engine's
promises on it: a seed alone equals it inside a population bit for bit, on any number of
threads; runs pickle without compiled objects and resume; the torch path stays available."""

import itertools
import pickle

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
# units (``_epoch_lanes``, which the default picks for short datasets of wide networks only)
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
