"""A one-hidden-layer perceptron batched over a population: parameters are rows of ``[P, D]``.

Each agent's parameters are one flat row; ``W1, b1, W2, b2`` are views into it, so gathering a
subset of agents (the ones still fitting) or an optimiser's state is a single index operation.
Gradients are written by hand: the net is tiny and hand-written backprop avoids autograd's
per-op overhead, which dominates at these sizes.

Hidden units are ``tanh(x / 2)`` (FANN's symmetric sigmoid, steepness 0.5), computed through
``2 sigmoid(x) - 1``: torch's sigmoid is faster than its tanh on these CPUs, and the affine part
folds into the output layer's weights.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

DTYPE = torch.float64


@dataclass(frozen=True)
class MLP:
    """Shape of a network: inputs -> hidden ``tanh(x/2)`` -> outputs (``tanh`` or linear)."""

    inputs: int
    hidden: int
    outputs: int
    squash_output: bool  # True: tanh output in [-1, 1] (the actor); False: linear (the critic)

    @property
    def size(self) -> int:
        return (self.inputs + 1) * self.hidden + (self.hidden + 1) * self.outputs

    def unpack(self, theta: torch.Tensor):
        """Views ``W1 [n,in,H], b1 [n,1,H], W2 [n,H,out], b2 [n,1,out]`` of ``theta [n, D]``."""
        n, i, h, o = theta.shape[0], self.inputs, self.hidden, self.outputs
        a, b, c = i * h, i * h + h, i * h + h + h * o
        return (
            theta[:, :a].view(n, i, h),
            theta[:, a:b].view(n, 1, h),
            theta[:, b:c].view(n, h, o),
            theta[:, c:].view(n, 1, o),
        )

    def init(self, rng: np.random.Generator, scale: float) -> torch.Tensor:
        """One agent's parameters, uniform in [-scale, scale], from that agent's own RNG."""
        return torch.from_numpy(rng.uniform(-scale, scale, self.size))

    def forward(self, w: tuple, x: torch.Tensor) -> tuple[torch.Tensor, tuple]:
        """Outputs ``[n, N, out]`` for inputs ``x [n, N, in]`` and weights ``w = unpack(theta)``;
        the cache feeds ``backward``.

        With s = sigmoid(z), the hidden layer is h = tanh(z/2) = 2s - 1, so the output layer
        h W2 + b2 equals s (2 W2) + (b2 - sum W2): the per-sample work is one sigmoid and no more
        passes over the hidden activations (the algebra is on the small weight tensors).
        """
        w1, b1, w2, b2 = w
        s = torch.bmm(x, w1).add_(b1).sigmoid_()
        w2x2 = w2 * 2
        y = torch.bmm(s, w2x2).add_(b2 - w2.sum(dim=1, keepdim=True))
        if self.squash_output:
            y = y.tanh_()
        return y, (x, s, y, w2x2)

    def backward(self, w: tuple, cache: tuple, grad_y: torch.Tensor, grad: tuple) -> None:
        """Write into ``grad = unpack(buffer)`` the gradient of a loss whose derivative w.r.t. the
        outputs is ``grad_y``."""
        x, s, y, w2x2 = cache
        g_w1, g_b1, g_w2, g_b2 = grad
        g_z2 = grad_y * (1 - y * y) if self.squash_output else grad_y
        # (results are copied into the flat buffer's views: bmm's out= on a strided view falls
        # back to one matmul per agent, several times slower)
        g_b2.copy_(g_z2.sum(dim=1, keepdim=True))
        g_w2.copy_(torch.bmm(s.transpose(1, 2), g_z2).mul_(2).sub_(g_b2))  # h^T g = 2 s^T g - sum g
        # dL/dz = dL/ds * s (1 - s), with dL/ds = g (2 W2)^T
        g_z1 = torch.bmm(g_z2, w2x2.transpose(1, 2)).mul_(torch.addcmul(s, s, s, value=-1))
        g_w1.copy_(torch.bmm(x.transpose(1, 2), g_z1))
        g_b1.copy_(g_z1.sum(dim=1, keepdim=True))

    def output(self, theta: torch.Tensor, x: torch.Tensor) -> torch.Tensor:
        """Outputs for parameters ``theta [n, D]`` (a one-off evaluation)."""
        return self.forward(self.unpack(theta), x)[0]

    def gradient(self, theta: torch.Tensor, x: torch.Tensor, loss_grad) -> torch.Tensor:
        """Gradient ``[n, D]`` of a loss given as ``loss_grad(outputs) -> d loss / d outputs``."""
        w = self.unpack(theta)
        y, cache = self.forward(w, x)
        grad = torch.empty_like(theta)
        self.backward(w, cache, loss_grad(y), self.unpack(grad))
        return grad
