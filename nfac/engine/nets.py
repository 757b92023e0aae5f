"""A one-hidden-layer perceptron batched over a population: parameters are rows of ``[P, D]``.

Each agent's parameters are one flat row; ``W1, b1, W2, b2`` are views into it, so gathering a
subset of agents (the ones still fitting) or an optimiser's state is a single index operation.
Gradients are written by hand: the net is tiny and hand-written backprop avoids autograd's
per-op overhead, which dominates at these sizes.

Hidden units are ``A tanh(B x)``: FANN's symmetric sigmoid with steepness 0.5 (A = 1, B = 1/2),
or the original code's LeCun option (A = sqrt 3, B = atanh(1/sqrt 3) ~ 0.6585, so f(1) = 1). They
are computed through ``A (2 sigmoid(2 B x) - 1)``: torch's sigmoid is faster than its tanh on
these CPUs, and the affine part folds into the output layer's weights. ``clip_derivative`` takes
every tanh unit's derivative at its value clipped to +-0.98, as FANN does, so that a saturated
unit keeps a few percent of its gradient.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import torch

DTYPE = torch.float64
LECUN_GAIN, LECUN_SLOPE = math.sqrt(3.0), math.atanh(1.0 / math.sqrt(3.0))
CLIP = 0.98  # FANN clips a tanh unit's value to +-0.98 before taking its derivative


@dataclass(frozen=True)
class MLP:
    """Shape of a network: inputs -> hidden ``tanh(x/2)`` -> outputs (``tanh`` or linear)."""

    inputs: int
    hidden: int
    outputs: int
    squash_output: bool  # True: tanh output in [-1, 1] (the actor); False: linear (the critic)
    lecun: bool = False  # hidden units sqrt(3) tanh(0.6585 x) instead of tanh(x / 2)
    clip_derivative: bool = False  # FANN's +-0.98 clip of tanh values in derivatives

    @property
    def gain(self) -> float:  # A in A tanh(B x)
        return LECUN_GAIN if self.lecun else 1.0

    @property
    def slope(self) -> float:  # 2 B: the hidden unit is A (2 sigmoid(2 B x) - 1)
        return 2.0 * LECUN_SLOPE if self.lecun else 1.0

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

    def init_lecun(self, rng: np.random.Generator) -> torch.Tensor:
        """The original code's LeCun initialisation: each weight N(0, sqrt(c) / 2), c the number
        of connections into its unit, the bias included (sic: not 1 / sqrt(c))."""
        hidden = (self.inputs + 1) * self.hidden
        std = np.full(self.size, math.sqrt(self.hidden + 1) / 2)
        std[:hidden] = math.sqrt(self.inputs + 1) / 2
        return torch.from_numpy(std * rng.standard_normal(self.size))

    def forward(self, w: tuple, x: torch.Tensor) -> tuple[torch.Tensor, tuple]:
        """Outputs ``[n, N, out]`` for inputs ``x [n, N, in]`` and weights ``w = unpack(theta)``;
        the cache feeds ``backward``.

        With s = sigmoid(k z), the hidden layer is h = A tanh(k z / 2) = A (2s - 1), so the output
        layer h W2 + b2 equals s (2A W2) + (b2 - A sum W2): the per-sample work is one sigmoid and
        no more passes over the hidden activations (the algebra is on the small weight tensors).
        """
        w1, b1, w2, b2 = w
        z = torch.bmm(x, w1).add_(b1)
        s = (z.mul_(self.slope) if self.lecun else z).sigmoid_()
        a = self.gain
        w2x2 = w2 * (2 * a)
        y = torch.bmm(s, w2x2).add_(b2 - a * w2.sum(dim=1, keepdim=True))
        if self.squash_output:
            y = y.tanh_()
        return y, (x, s, y, w2x2)

    def backward(self, w: tuple, cache: tuple, grad_y: torch.Tensor, grad: tuple) -> None:
        """Write into ``grad = unpack(buffer)`` the gradient of a loss whose derivative w.r.t. the
        outputs is ``grad_y``."""
        x, s, y, w2x2 = cache
        g_w1, g_b1, g_w2, g_b2 = grad
        a = self.gain
        if self.squash_output:
            yc = y.clamp(-CLIP, CLIP) if self.clip_derivative else y
            g_z2 = grad_y * (1 - yc * yc)
        else:
            g_z2 = grad_y
        # (results are copied into the flat buffer's views: bmm's out= on a strided view falls
        # back to one matmul per agent, several times slower)
        g_b2.copy_(g_z2.sum(dim=1, keepdim=True))
        # h^T g = 2A s^T g - A sum g
        g_w2.copy_(torch.bmm(s.transpose(1, 2), g_z2).mul_(2 * a).sub_(g_b2 * a))
        # dL/dz = dL/ds * k s (1 - s), with dL/ds = g (2A W2)^T; the clip keeps s in
        # [0.01, 0.99], i.e. the tanh value 2s - 1 in [-0.98, 0.98]
        sc = s.clamp((1 - CLIP) / 2, (1 + CLIP) / 2) if self.clip_derivative else s
        ds = torch.addcmul(sc, sc, sc, value=-1)
        if self.lecun:
            ds.mul_(self.slope)
        g_z1 = torch.bmm(g_z2, w2x2.transpose(1, 2)).mul_(ds)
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
