"""The batched MLP's hand-written gradients and the iRprop- rule."""

import numpy as np
import pytest
import torch

from nfac.engine.nets import MLP
from nfac.engine.rprop import RpropState, irprop_minus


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
