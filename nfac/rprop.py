"""iRprop- (Igel & Huesken 2000) over stacked parameters ``[n, D]``: elementwise, so one call is n
independent optimisers. Constants are FANN's defaults.

``torch.optim.Rprop`` implements the same rule (no weight backtracking; after a sign change the
step shrinks, the weight stays, and the stored gradient is zeroed), which the tests check. It is
not used directly because only the agents still fitting are updated each epoch: their rows of the
optimiser state are gathered and scattered with the parameters. (FANN's own code differs in two
details that are not part of iRprop-: it grows the step when a gradient is exactly zero and then
moves the weight by ``+step``, and it floors the step at 1e-4.)
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

ETA_PLUS, ETA_MINUS = 1.2, 0.5
STEP_INIT, STEP_MAX, STEP_MIN = 0.1, 50.0, 0.0


@dataclass
class RpropState:
    """Per-parameter step sizes and the previous gradient, ``[n, D]`` each."""

    step: torch.Tensor
    prev_grad: torch.Tensor

    @classmethod
    def fresh(cls, n: int, size: int, dtype: torch.dtype = torch.float64) -> RpropState:
        return cls(torch.full((n, size), STEP_INIT, dtype=dtype), torch.zeros(n, size, dtype=dtype))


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
