"""FANN 2.2.0 itself as the oracle of the ``rprop=fann`` fits: the library the original code
trained with (``libdoublefann``, through ``benchmarks/libfann.py``) and the engine fit the same
net from the same weights on the same seeded data, and after 1000 epochs every weight is equal,
bit for bit, on the torch path and on both layouts of the compiled kernel. Cartpole's nets (4
inputs) and a 6-input net (the kernel's general-input loops) are compared.

FANN is set up as ``preset=original`` fits: ``FANN_TRAIN_RPROP`` with FANN's own constants, hidden
units ``FANN_SIGMOID_SYMMETRIC`` at steepness 0.5 (tanh(x / 2)), a linear critic or a tanh actor,
the linear or the tanh error function, and no stopping rule (the engine's tolerance is 0, so both
run every epoch). FANN always clips a tanh unit's value at +-0.98 in its derivative: the engine's
``clip_derivative``. LeCun units are not FANN 2.2.0 activations and are not compared. Rprop reads
only gradient signs, so the weights agree bitwise although the two sum in other orders.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import torch

from benchmarks import libfann
from nfac.engine import kernel, rprop
from nfac.engine.fit import Fitting
from nfac.engine.nets import MLP

pytestmark = pytest.mark.skipif(
    libfann.load() is None,
    reason="libdoublefann (FANN 2.2.0) is not installed: apt-get install libfann-dev",
)
EPOCHS = 1000
# the engine's fit paths: torch, and the kernel with each layout forced on every dataset
PATHS = {"torch": None, "samples": (0, 16), "units": (10**6, 0)}
KINDS = {"critic": (False, 20), "actor": (True, 5)}  # (tanh output, hidden units): Cartpole's
# seeded cases: (dataset length, weights' scale, inputs): the engine's initial scale on a
# Cartpole episode, larger weights on a longer one, which saturate units past the +-0.98 clip,
# and a short dataset of 6 inputs
CASES = [(13, 0.1, 4), (36, 1.0, 4), (8, 0.5, 6)]


@pytest.fixture(autouse=True, scope="module")
def one_torch_thread():
    """The torch path's fits on one thread: on a shared machine more threads only spin."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


def case(kind: str, n: int, scale: float, inputs: int = 4, seed: int = 0):
    """The net, its initial weights, inputs like Cartpole's states and targets like its fits':
    actions in [-1, 1] for the actor, values up to 1.95 / (1 - 0.95) for the critic."""
    squash, hidden = KINDS[kind]
    net = MLP(inputs, hidden, 1, squash_output=squash, clip_derivative=True)
    rng = np.random.default_rng(seed)
    theta = net.init(rng, scale).numpy()
    x = rng.normal(size=(n, inputs)) * ([0.2, 1.0, 0.1, 1.0] + [0.5] * (inputs - 4))
    y = rng.uniform(-1, 1, n) if squash else rng.uniform(-1, 39, n)
    return net, theta, x, y


def engine_fits(net, theta, fits, error, path, monkeypatch, keep_rprop=False):
    """The engine's weights after ``EPOCHS`` epochs of each fit ``(x, y)`` in turn."""
    if PATHS[path] is not None:
        below, min_units = PATHS[path]
        monkeypatch.setattr(kernel, "LANES_BELOW", below)
        monkeypatch.setattr(kernel, "LANES_MIN_UNITS", min_units)
    n = max(len(x) for x, _ in fits)
    backend = "torch" if path == "torch" else "numba"
    f = Fitting(net, 1, n, 0.0, EPOCHS, error, "fann", backend=backend)
    params = torch.from_numpy(theta.copy())[None]
    for x, y in fits:
        y = torch.from_numpy(y)[None, :, None]
        f.start(np.array([0]), torch.from_numpy(x)[None], y, torch.ones_like(y),
                np.array([len(x)]), keep_rprop=keep_rprop)  # fmt: skip
        while f.active.any():
            f.epoch(params)
        assert f.epochs[0] == EPOCHS  # no stopping rule: every epoch ran
    return params[0].numpy()


def fann_fits(net, theta, fits, error):
    """FANN's weights after ``EPOCHS`` calls of ``fann_train_epoch`` on each fit in turn (FANN
    keeps its Rprop state in the network from one fit to the next)."""
    ann = libfann.Net(net.inputs, net.hidden, net.squash_output, error)
    ann.weights = theta
    for x, y in fits:
        data = libfann.Data(x, y)
        for _ in range(EPOCHS):
            ann.train_epoch(data)
    return ann.weights


def needs_kernel(path):
    if path != "torch" and not kernel.AVAILABLE:
        pytest.skip("numba is not installed: the kernel's layouts are not compared")


@pytest.mark.parametrize("kind", list(KINDS))
def test_the_wrapper_holds_the_engines_net(kind):
    """Weights written in the engine's layout read back unchanged, and FANN's outputs are the
    engine's net's (to rounding): the two nets are the same function of the same weights."""
    net, theta, x, _ = case(kind, 36, 1.0)
    ann = libfann.Net(net.inputs, net.hidden, net.squash_output)
    ann.weights = theta
    np.testing.assert_array_equal(ann.weights, theta)
    mine = net.output(torch.from_numpy(theta)[None], torch.from_numpy(x)[None])[0, :, 0]
    np.testing.assert_allclose(ann.run(x), mine.numpy(), rtol=0, atol=1e-13)


@pytest.mark.parametrize("n,scale,inputs", CASES)
@pytest.mark.parametrize("kind,error", list(itertools.product(KINDS, ["squared", "tanh"])))
@pytest.mark.parametrize("path", list(PATHS))
def test_rprop_fann_fits_equal_fanns_bit_for_bit(path, kind, error, n, scale, inputs, monkeypatch):
    needs_kernel(path)
    net, theta, x, y = case(kind, n, scale, inputs)
    want = fann_fits(net, theta, [(x, y)], error)
    got = engine_fits(net, theta, [(x, y)], error, path, monkeypatch)
    assert not np.array_equal(want, theta)  # the fit moved the weights
    np.testing.assert_array_equal(got, want)


@pytest.mark.parametrize("path", list(PATHS))
def test_an_actor_that_keeps_its_rprop_state_follows_fann_across_fits(path, monkeypatch):
    """``persist_actor_rprop``: FANN keeps step sizes and previous slopes inside the network, so
    a second fit on new data continues from the first's state."""
    needs_kernel(path)
    net, theta, x, y = case("actor", 22, 0.1)
    _, _, x2, y2 = case("actor", 17, 0.1, seed=1)
    fits = [(x, y), (x2, y2)]
    want = fann_fits(net, theta, fits, "tanh")
    np.testing.assert_array_equal(
        engine_fits(net, theta, fits, "tanh", path, monkeypatch, keep_rprop=True), want
    )


def test_the_saturated_cases_exercise_the_derivative_clip(monkeypatch):
    """The comparison is sharp where it must be: on the saturated case the engine without
    ``clip_derivative``, or with the double 1.2 as FANN's increase factor, parts from FANN."""
    net, theta, x, y = case("critic", *CASES[1])
    want = fann_fits(net, theta, [(x, y)], "squared")
    unclipped = MLP(4, net.hidden, 1, squash_output=False, clip_derivative=False)
    assert not np.array_equal(
        engine_fits(unclipped, theta, [(x, y)], "squared", "torch", monkeypatch), want
    )
    monkeypatch.setattr(rprop, "FANN_ETA_PLUS", 1.2)
    ratio_12 = engine_fits(net, theta, [(x, y)], "squared", "torch", monkeypatch)
    assert not np.array_equal(ratio_12, want)
