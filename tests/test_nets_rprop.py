"""The batched MLP's hand-written gradients, the iRprop- rule, and the fits built on them: when a
fit stops, its fresh Rprop state, the tanh error function."""

import numpy as np
import pytest
import torch

from nfac.engine.fit import SATURATION, Fitting, error_signal
from nfac.engine.nets import CLIP, MLP
from nfac.engine.rprop import (
    FANN_ETA_PLUS,
    STEP_INIT,
    RpropState,
    fann_irprop_minus,
    irprop_minus,
)


@pytest.mark.parametrize("squash", [True, False])
def test_hand_written_gradient_equals_autograd(squash):
    net = MLP(4, 7, 1, squash_output=squash)
    rng = np.random.default_rng(0)
    theta = torch.stack([net.init(rng, 0.5) for _ in range(3)])
    x = torch.from_numpy(rng.normal(size=(3, 11, 4)))
    target = torch.from_numpy(rng.normal(size=(3, 11, 1)))

    grad = net.gradient(theta, x, lambda y: y - target)

    leaf = theta.clone().requires_grad_(True)
    w1, b1, w2, b2 = net.unpack(leaf)
    hidden = torch.tanh(0.5 * (x @ w1 + b1))  # the specification, not the fast form
    y = hidden @ w2 + b2
    y = torch.tanh(y) if squash else y
    (0.5 * ((y - target) ** 2).sum()).backward()
    torch.testing.assert_close(grad, leaf.grad, rtol=1e-12, atol=1e-12)


def test_hidden_units_are_tanh_half_x():
    net = MLP(1, 1, 1, squash_output=False)
    theta = torch.tensor([[2.0, 0.5, 3.0, 0.25]], dtype=torch.float64)  # w1, b1, w2, b2
    x = torch.tensor([[[0.7]]], dtype=torch.float64)
    expected = 3.0 * np.tanh(0.5 * (2.0 * 0.7 + 0.5)) + 0.25
    assert net.output(theta, x).item() == pytest.approx(expected, rel=1e-14)


def test_irprop_minus_hand_computed_example():
    """Three weights: same sign, sign change, zero gradient."""
    theta = torch.tensor([[1.0, 1.0, 1.0]], dtype=torch.float64)
    state = RpropState.fresh(1, 3)
    irprop_minus(theta, torch.tensor([[2.0, -3.0, 0.0]], dtype=torch.float64), state)
    # first step: no previous gradient, steps stay 0.1, move against the gradient's sign
    torch.testing.assert_close(theta, torch.tensor([[0.9, 1.1, 1.0]], dtype=torch.float64))
    irprop_minus(theta, torch.tensor([[1.0, 4.0, 0.0]], dtype=torch.float64), state)
    # w0: same sign -> step 0.12, moves; w1: sign change -> step 0.05, no move, memory zeroed
    torch.testing.assert_close(state.step, torch.tensor([[0.12, 0.05, 0.1]], dtype=torch.float64))
    torch.testing.assert_close(theta, torch.tensor([[0.78, 1.1, 1.0]], dtype=torch.float64))
    torch.testing.assert_close(
        state.prev_grad, torch.tensor([[1.0, 0.0, 0.0]], dtype=torch.float64)
    )
    irprop_minus(theta, torch.tensor([[1.0, 4.0, 0.0]], dtype=torch.float64), state)
    # w1: after the zeroed memory, no shrink again: moves by the reduced step 0.05
    torch.testing.assert_close(
        theta, torch.tensor([[0.78 - 0.144, 1.05, 1.0]], dtype=torch.float64)
    )


def test_step_size_bounds():
    theta = torch.zeros(1, 1, dtype=torch.float64)
    state = RpropState.fresh(1, 1)
    for _ in range(60):
        irprop_minus(theta, torch.ones(1, 1, dtype=torch.float64), state)
    assert state.step.item() == 50.0


def test_irprop_minus_equals_torch_rprop_with_fann_constants():
    """torch.optim.Rprop is iRprop-: with FANN's constants it takes exactly our steps."""
    net = MLP(4, 5, 1, squash_output=True)
    rng = np.random.default_rng(1)
    theta = net.init(rng, 0.1)[None]
    x = torch.from_numpy(rng.normal(size=(1, 30, 4)))
    target = torch.from_numpy(rng.uniform(-1, 1, size=(1, 30, 1)))
    ours, state = theta.clone(), RpropState.fresh(1, net.size)
    ref = theta.clone().requires_grad_(True)
    opt = torch.optim.Rprop([ref], lr=0.1, etas=(0.5, 1.2), step_sizes=(0.0, 50.0))
    for _ in range(200):
        irprop_minus(ours, net.gradient(ours, x, lambda y: y - target), state)
        opt.zero_grad()
        ref.grad = net.gradient(ref.detach(), x, lambda y: y - target)
        opt.step()
    torch.testing.assert_close(ours, ref.detach(), rtol=0, atol=1e-12)


def test_rprop_constants_are_the_same_in_the_compiled_module():
    """numba's cache sees only nfac/engine/compiled.py, so its copies of the Rprop constants
    cannot import them: they are pinned equal here."""
    from nfac.engine import compiled, rprop

    names = ["ETA_PLUS", "ETA_MINUS", "STEP_MAX", "STEP_MIN", "FANN_STEP_FLOOR"]
    names += ["FANN_WEIGHT_LIMIT", "FANN_ETA_PLUS"]
    assert {n: getattr(compiled, n) for n in names} == {n: getattr(rprop, n) for n in names}


def test_fanns_rprop_uses_fanns_float_constants():
    """FANN 2.2.0 stores rprop_increase_factor and rprop_delta_zero as C floats (1.2f, 0.1f)."""
    from nfac.engine.rprop import FANN_ETA_PLUS, STEP_INITS, fann_irprop_minus

    assert FANN_ETA_PLUS == float(np.float32(1.2)) != 1.2
    assert {"irprop-": 0.1, "fann": float(np.float32(0.1))} == STEP_INITS
    theta, state = (
        torch.zeros(1, 2, dtype=torch.float64),
        RpropState.fresh(1, 2, STEP_INITS["fann"]),
    )
    for _ in range(2):  # the same sign twice: the step grows by 1.2f each time
        fann_irprop_minus(theta, torch.tensor([[1.0, -1.0]], dtype=torch.float64), state)
    step = float(np.float32(0.1)) * FANN_ETA_PLUS * FANN_ETA_PLUS
    assert state.step[0].tolist() == [step, step]


# --- fits: when they stop, a fresh Rprop state, the tanh error ---------------------------------


def fitting(tolerance: float, max_epochs: int = 1000, error: str = "squared") -> Fitting:
    return Fitting(MLP(4, 5, 1, squash_output=False), 1, 16, tolerance, max_epochs, error)


def data(scale: float = 1.0):
    rng = np.random.default_rng(3)
    x = torch.from_numpy(rng.normal(size=(1, 16, 4)))
    y = torch.from_numpy(rng.normal(size=(1, 16, 1)) * scale)
    return x, y, torch.ones(1, 16, 1, dtype=torch.float64)


def run_fit(fit: Fitting, theta: torch.Tensor) -> int:
    epochs = 0
    while fit.active[0]:
        fit.epoch(theta)
        epochs += 1
    return epochs


def zeros() -> torch.Tensor:
    return torch.zeros(1, MLP(4, 5, 1, False).size, dtype=torch.float64)


def test_a_fit_starts_from_a_fresh_rprop_state():
    fit, theta = fitting(0.0, max_epochs=20), zeros() + 0.1
    x, y, mask = data()
    fit.start(np.array([0]), x, y, mask, np.array([16]))
    run_fit(fit, theta)
    assert not torch.all(fit.rprop.step == STEP_INIT)  # steps adapted during the fit
    fit.start(np.array([0]), x, y, mask, np.array([16]))
    assert torch.all(fit.rprop.step == STEP_INIT) and torch.all(fit.rprop.prev_grad == 0)


def test_a_fit_stops_after_two_calm_epochs_not_one():
    """With a tolerance far above every change of the MSE (but below the MSE itself), epoch 1
    has nothing to compare with, epochs 2 and 3 are calm: the fit ends at epoch 3."""
    fit, theta = fitting(tolerance=1e3), zeros()
    x, y, mask = data(scale=1e3)  # MSE ~ 1e6: far above the tolerance
    fit.start(np.array([0]), x, y, mask, np.array([16]))
    assert run_fit(fit, theta) == 3 and fit.epochs[0] == 3
    assert fit.mse[0] > 1e3


def test_a_fit_stops_below_its_tolerance_and_at_its_epoch_cap():
    fit, theta = fitting(tolerance=1e9), zeros()
    fit.start(np.array([0]), *data(), np.array([16]))
    assert run_fit(fit, theta) == 1  # MSE below the tolerance at once
    fit, theta = fitting(tolerance=0.0, max_epochs=7), zeros()
    fit.start(np.array([0]), *data(), np.array([16]))
    assert run_fit(fit, theta) == 7


def test_the_tanh_error_function():
    d = torch.tensor([0.5, -0.5, 0.0, 1.5])
    plain = error_signal(d, "tanh", symmetric_output=False)
    np.testing.assert_allclose(plain[:3].numpy(), [np.log(3.0), -np.log(3.0), 0.0])
    assert plain[3] == SATURATION  # |d| >= 1: saturated
    halved = error_signal(d, "tanh", symmetric_output=True)  # tanh outputs: d / 2
    np.testing.assert_allclose(halved[0].item(), np.log(1.25 / 0.75))
    assert error_signal(d, "squared", symmetric_output=True) is d


def test_a_tanh_error_fit_learns():
    fit, theta = fitting(0.0, max_epochs=200, error="tanh"), zeros()
    x, y, mask = data(scale=0.3)
    fit.start(np.array([0]), x, y, mask, np.array([16]))
    fit.epoch(theta)
    first = fit.mse[0]
    run_fit(fit, theta)
    assert fit.mse[0] < 0.6 * first


# --- the net against its definition, in tanh form: A tanh(B (x W1 + b1)) W2 + b2 -------------

A_LECUN, B_LECUN = 1.7320508075688772, 0.6584789484624084  # sqrt 3, atanh(1 / sqrt 3)
SHAPES = [(squash, lecun) for squash in (False, True) for lecun in (False, True)]


def reference(net: MLP, theta: torch.Tensor, x: torch.Tensor, clip: bool = False):
    """The net's outputs and the gradient of sum(g * outputs) written out in tanh form (FANN's
    clipped derivatives where ``clip``), independently of the sigmoid form the net uses."""
    a, b = (A_LECUN, B_LECUN) if net.lecun else (1.0, 0.5)
    w1, b1, w2, b2 = (t.clone() for t in net.unpack(theta))
    t = torch.tanh(b * (torch.bmm(x, w1) + b1))
    y = torch.bmm(a * t, w2) + b2
    out = torch.tanh(y) if net.squash_output else y
    g = torch.linspace(-1.0, 1.0, out.numel(), dtype=torch.float64).view(out.shape)
    clipped = (lambda v: v.clamp(-CLIP, CLIP)) if clip else (lambda v: v)
    dy = g * (1 - clipped(out) ** 2) if net.squash_output else g
    dz = torch.bmm(dy, w2.transpose(1, 2)) * a * b * (1 - clipped(t) ** 2)
    grads = (torch.bmm(x.transpose(1, 2), dz), dz.sum(1, keepdim=True),
             torch.bmm(a * t.transpose(1, 2), dy), dy.sum(1, keepdim=True))  # fmt: skip
    return out, torch.cat([q.reshape(len(theta), -1) for q in grads], dim=1), g


@pytest.mark.parametrize("clip", [False, True])
@pytest.mark.parametrize("squash,lecun", SHAPES)
def test_outputs_and_gradients_match_the_tanh_definition(squash, lecun, clip):
    net = MLP(3, 6, 1, squash_output=squash, lecun=lecun, clip_derivative=clip)
    rng = np.random.default_rng(1)
    theta = torch.from_numpy(rng.normal(scale=2.0, size=(2, net.size)))  # some units saturate
    x = torch.from_numpy(rng.normal(scale=2.0, size=(2, 9, 3)))
    want, want_grad, g = reference(net, theta, x, clip)
    torch.testing.assert_close(net.output(theta, x), want, rtol=1e-12, atol=1e-12)
    torch.testing.assert_close(
        net.gradient(theta, x, lambda y: g), want_grad, rtol=1e-10, atol=1e-10
    )


def test_a_lecun_unit_gives_one_at_one():
    net = MLP(1, 1, 1, squash_output=False, lecun=True)
    theta = torch.tensor([[1.0, 0.0, 1.0, 0.0]], dtype=torch.float64)  # y = h(x)
    y = net.output(theta, torch.ones(1, 1, 1, dtype=torch.float64))
    assert y.item() == pytest.approx(1.0, abs=1e-12)


def test_the_lecun_initialisation_draws_each_layer_with_its_own_spread():
    net = MLP(4, 300, 1, squash_output=True, lecun=True)
    theta = torch.stack([net.init_lecun(np.random.default_rng(s)) for s in range(4)])
    hidden = (net.inputs + 1) * net.hidden
    assert theta[:, :hidden].std().item() == pytest.approx(np.sqrt(5) / 2, rel=0.05)
    assert theta[:, hidden:].std().item() == pytest.approx(np.sqrt(301) / 2, rel=0.1)
    assert abs(theta.mean().item()) < 0.2


# --- FANN's own iRprop- ----------------------------------------------------------------------


def test_fanns_rprop_hand_computed_example():
    """Same sign, sign change, zero product with a step below the floor, no previous gradient."""
    theta = torch.zeros(1, 4, dtype=torch.float64)
    state = RpropState(
        torch.tensor([[0.1, 0.1, 1e-5, 0.1]], dtype=torch.float64),
        torch.tensor([[1.0, 1.0, 1.0, 0.0]], dtype=torch.float64),
    )
    fann_irprop_minus(theta, torch.tensor([[2.0, -2.0, 0.0, 3.0]], dtype=torch.float64), state)
    grow = FANN_ETA_PLUS
    torch.testing.assert_close(
        state.step, torch.tensor([[0.1 * grow, 0.05, 1e-4 * grow, 0.1 * grow]], dtype=torch.float64)
    )
    # grad > 0: down; a zeroed (changed) or zero gradient: up by the step
    torch.testing.assert_close(
        theta, torch.tensor([[-0.1 * grow, 0.05, 1e-4 * grow, -0.1 * grow]], dtype=torch.float64)
    )
    torch.testing.assert_close(
        state.prev_grad, torch.tensor([[2.0, 0.0, 0.0, 3.0]], dtype=torch.float64)
    )


def test_fanns_rprop_keeps_weights_within_1500():
    theta = torch.tensor([[1499.99, -1499.99]], dtype=torch.float64)
    state = RpropState.fresh(1, 2, 0.1)
    fann_irprop_minus(theta, torch.tensor([[-1.0, 1.0]], dtype=torch.float64), state)
    assert theta.tolist() == [[1500.0, -1500.0]]


# --- FANN's convergence rule: the MSE of halved differences, three epochs before stopping ----


def test_fanns_convergence_rule_scales_the_mse_and_waits_three_epochs():
    net = MLP(4, 5, 1, squash_output=True)
    x, y, mask = data(scale=0.3)
    y = y.clamp(-0.9, 0.9)
    mse = {}
    for fann in (False, True):
        fit = Fitting(net, 1, 16, 1e9, 50, fann_convergence=fann)
        fit.start(np.array([0]), x, y, mask, np.array([16]))
        epochs = run_fit(fit, zeros())
        mse[fann] = fit.mse[0]
        assert epochs == (3 if fann else 1)  # below the tolerance at once
    fit = Fitting(net, 1, 16, 1e9, 1, fann_convergence=True)
    fit.start(np.array([0]), x, y, mask, np.array([16]))
    fit.epoch(zeros())
    assert fit.mse[0] == pytest.approx(mse[False] / 4, rel=1e-12)  # the same first epoch, halved
    fit = Fitting(net, 1, 16, 0.0, 5, fann_convergence=True)
    fit.start(np.array([0]), x, y, mask, np.array([16]))
    assert run_fit(fit, zeros()) == 6  # FANN counts its epochs from 0: one more than the cap


def test_a_fit_stops_at_its_first_epoch_below_the_tolerance_after_the_first():
    """MSE 12.62 at epoch 1 (above 12.5), 12.44 at epoch 2 (below): the fit ends at epoch 2, not
    one epoch later, where its two calm epochs would end it."""
    fit, theta = fitting(tolerance=12.5), zeros()
    fit.start(np.array([0]), *data(scale=3.0), np.array([16]))
    fit.epoch(theta)
    assert fit.mse[0] > 12.5 and fit.active[0]
    fit.epoch(theta)
    assert fit.mse[0] < 12.5 and not fit.active[0] and fit.epochs[0] == 2
