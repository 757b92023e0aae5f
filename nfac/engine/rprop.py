"""iRprop- (Igel & Huesken 2000) over stacked parameters ``[n, D]``: elementwise, so one call is n
independent optimisers. Constants are FANN's defaults.

``torch.optim.Rprop`` implements the same rule (no weight backtracking; after a sign change the
step shrinks, the weight stays, and the stored gradient is zeroed), which the tests check. It is
not used directly because only the agents still fitting are updated each epoch: their rows of the
optimiser state are gathered and scattered with the parameters.

``fann_irprop_minus`` is FANN 2.2's own variant (``fann_update_weights_irpropm``), which the
original NFAC code trained with. It differs from iRprop- in three details: the previous step is
floored at 1e-4 before it is scaled; after a sign change (or a zero gradient) the "slope" is 0 and
the weight still moves, by ``+step``; and weights are clipped to +-1500.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

ETA_PLUS, ETA_MINUS = 1.2, 0.5
STEP_INIT, STEP_MAX, STEP_MIN = 0.1, 50.0, 0.0
FANN_STEP_FLOOR, FANN_WEIGHT_LIMIT = 1e-4, 1500.0
# FANN 2.2.0 keeps its increase factor and initial step in float fields (1.2f, 0.1f): as doubles
# they differ from 1.2 and 0.1 by about 5e-8, which flips a step decision within 60-100 epochs
# (measured against libdoublefann; docs/fidelity.md). Its other constants are exact in float.
FANN_ETA_PLUS, FANN_STEP_INIT = 1.2000000476837158, 0.10000000149011612  # float32(1.2), (0.1)
STEP_INITS = {"irprop-": STEP_INIT, "fann": FANN_STEP_INIT}  # each rule's initial step


@dataclass
class RpropState:
    """Per-parameter step sizes and the previous gradient, ``[n, D]`` each."""

    step: torch.Tensor
    prev_grad: torch.Tensor

    @classmethod
    def fresh(
        cls, n: int, size: int, step: float = STEP_INIT, dtype: torch.dtype = torch.float64
    ) -> RpropState:
        return cls(torch.full((n, size), step, dtype=dtype), torch.zeros(n, size, dtype=dtype))


def irprop_minus(theta: torch.Tensor, grad: torch.Tensor, state: RpropState) -> None:
    """One iRprop- step in place on ``theta``; ``grad`` is consumed.

    Written with arithmetic on signs rather than boolean masks: ``masked_fill``/``where`` on
    float64 measured ~15x slower per element than a multiply on these CPUs.
    """
    agreement = (grad * state.prev_grad).sign_()  # +1 same sign, -1 sign change, 0 either zero
    grow = agreement.clamp(min=0.0)
    shrink = grow - agreement
    factor = (grow * (ETA_PLUS - 1.0)).add_(1.0).sub_(shrink * (1.0 - ETA_MINUS))
    state.step.mul_(factor).clamp_(STEP_MIN, STEP_MAX)
    grad.mul_(1.0 - shrink)  # after a sign change: no move now, and no sign memory
    theta.addcmul_(grad.sign(), state.step, value=-1.0)
    state.prev_grad.copy_(grad)


def fann_irprop_minus(theta: torch.Tensor, grad: torch.Tensor, state: RpropState) -> None:
    """One step of FANN's iRprop- in place on ``theta``; ``grad`` (dE/dw) is consumed.

    FANN's slope is -grad. Per weight: step = max(step, 1e-4); if slope * previous slope >= 0 the
    step grows (x1.2f, at most 50), else it shrinks (x0.5) and the slope is zeroed; the weight
    moves by -step if slope < 0, else by +step (a zero slope included); |w| <= 1500.
    """
    agreement = (grad * state.prev_grad).sign_()
    changed = agreement.clamp(max=0.0).neg_()  # 1 where the sign changed
    factor = (1.0 - changed).mul_(FANN_ETA_PLUS - 1.0).add_(1.0).sub_(changed * (1.0 - ETA_MINUS))
    state.step.clamp_(min=FANN_STEP_FLOOR).mul_(factor).clamp_(STEP_MIN, STEP_MAX)
    grad.mul_(1.0 - changed)
    # slope < 0 <=> grad > 0: move down; otherwise (grad <= 0) move up
    direction = (grad > 0).to(grad.dtype).mul_(-2.0).add_(1.0)
    theta.addcmul_(direction, state.step).clamp_(-FANN_WEIGHT_LIMIT, FANN_WEIGHT_LIMIT)
    state.prev_grad.copy_(grad)


RULES = {"irprop-": irprop_minus, "fann": fann_irprop_minus}
