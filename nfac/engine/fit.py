"""Full-batch iRprop- fits of one network kind for whichever agents are fitting, one epoch per call.

Each agent fits its own padded dataset toward its own targets and stops on its own: when its MSE
changes by less than ``tolerance`` twice in a row, falls below ``tolerance``, or reaches the epoch
cap. With ``fann_convergence`` the bookkeeping is FANN's and the original's ``Converger``: a tanh
output's MSE is taken on halved errors (its range is 2), the below-tolerance stop is only checked
from the third epoch, and the cap allows one more epoch. Only the agents still fitting are
computed, padded to the longest dataset among them, so a batch costs the sum of its agents'
epochs rather than P times the slowest. Losses are per agent
(sums over its own samples), never averaged across agents.

The fitting agents' rows (data, parameters, Rprop state) are gathered into compact working sets
that are reused epoch after epoch and written back only when their membership changes. Agents are
grouped by dataset length (powers of two), so a short episode is never padded to a long one's
length: an agent costs at most twice its own data. A class with more agents than fit in the
cache is split into chunks (about ``CHUNK_ELEMENTS`` hidden activations each): past that size an
epoch is bound by memory traffic, not arithmetic.

Two paths compute the same fits. ``torch`` (above) runs one epoch per call, batched over agents.
``numba`` (``nfac.engine.kernel``) runs each fitting agent's whole fit, every epoch, in one compiled
call, agent by agent (and across threads): one call of ``epoch`` then ends every fit. The
bookkeeping (epochs, MSE, calm count, Rprop state) is the same and lives in the same arrays, so a
run can switch paths between calls (``Fitting.epoch(backend=...)``). ``auto`` is ``numba`` where
it imports and compiles, else ``torch``. ``nfac.engine.kernel`` says what holds numerically.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable

import numpy as np
import torch

from nfac.engine import kernel
from nfac.engine.nets import MLP
from nfac.engine.rprop import RULES, STEP_INITS, RpropState

SATURATION = 17.0  # FANN's value for the tanh error of a saturated difference
NO_AGENTS = np.zeros(0, dtype=np.int64)
MIN_WIDTH = 16
CHUNK_ELEMENTS = 1 << 17  # hidden activations per batched epoch: ~1 MB of float64 per tensor


def width_class(length: np.ndarray) -> np.ndarray:
    """Padded width of a dataset: the next power of two (at least MIN_WIDTH)."""
    return np.maximum(MIN_WIDTH, 2 ** np.ceil(np.log2(np.maximum(length, 1)))).astype(np.int64)


def error_signal(diff: torch.Tensor, kind: str, symmetric_output: bool) -> torch.Tensor:
    """The error back-propagated for ``target - output``: plain, or FANN's ``tanh`` error.

    FANN's tanh error replaces ``d`` by ``log((1 + d) / (1 - d))`` (saturating at +-17), after
    halving ``d`` for symmetric (tanh) outputs whose range is 2.
    """
    if kind == "squared":
        return diff
    d = diff / 2 if symmetric_output else diff
    inside = d.abs() < 0.9999999
    safe = torch.where(inside, d, torch.zeros_like(d))
    return torch.where(inside, torch.log((1 + safe) / (1 - safe)), SATURATION * d.sign())


class _WorkingSet:
    """Compact copies of the fitting agents' rows, valid while that set of agents is unchanged."""

    def __init__(self, fit: Fitting, theta: torch.Tensor, idx: np.ndarray):
        self.idx, self.rows = idx, torch.from_numpy(idx)
        width = int(fit.length[idx].max())
        self.x, self.y = fit.x[self.rows, :width], fit.y[self.rows, :width]
        self.mask, self.own = fit.mask[self.rows, :width], fit.own[self.rows, :width]
        self.size = torch.from_numpy(fit.size[idx]).to(torch.float64)
        self.params = theta[self.rows]
        self.rprop = RpropState(fit.rprop.step[self.rows], fit.rprop.prev_grad[self.rows])
        self.grad = torch.empty_like(self.params)
        # views made once per working set: view creation costs as much as a small matmul
        self.weights, self.grads = fit.net.unpack(self.params), fit.net.unpack(self.grad)

    def write_back(self, fit: Fitting, theta: torch.Tensor) -> None:
        theta[self.rows] = self.params
        fit.rprop.step[self.rows], fit.rprop.prev_grad[self.rows] = (
            self.rprop.step,
            self.rprop.prev_grad,
        )


class Fitting:
    """Fit jobs of one network kind for a population of ``n`` agents with datasets up to ``T``."""

    def __init__(
        self,
        net: MLP,
        n: int,
        capacity: int,
        tolerance: float,
        max_epochs: int,
        error: str = "squared",
        rprop: str = "irprop-",
        fann_convergence: bool = False,
        backend: str = "torch",
    ):
        self.net, self.tolerance, self.max_epochs, self.error = net, tolerance, max_epochs, error
        self.rule, self.fann_convergence = RULES[rprop], fann_convergence
        self.rule_name, self.backend = rprop, backend
        # FANN's MSE of a tanh output is on halved differences: (d / 2)^2
        self.mse_scale = 0.25 if fann_convergence and net.squash_output else 1.0
        self.min_epochs_below = 3 if fann_convergence else 1
        self.epoch_cap = max_epochs + 1 if fann_convergence else max_epochs
        self.x = torch.zeros(n, capacity, net.inputs, dtype=torch.float64)
        self.y = torch.zeros(n, capacity, net.outputs, dtype=torch.float64)
        self.mask = torch.zeros(n, capacity, 1, dtype=torch.float64)
        # targets that are the net's own outputs at the fit's start: the torch path takes them
        # from its first epoch's forward pass (an output computed in another batch shape can
        # differ in the last bit, and Rprop, following signs, would step on that noise)
        self.own = torch.zeros(n, capacity, 1, dtype=torch.bool)
        self.first = np.zeros(n, dtype=bool)  # no epoch yet on the torch path
        self.size = np.zeros(n, dtype=np.int64)  # samples that count (mask 1)
        self.length = np.zeros(n, dtype=np.int64)  # dataset length (the mask may zero some)
        self.step_init = STEP_INITS[rprop]
        self.rprop = RpropState.fresh(n, net.size, self.step_init)
        self.active = np.zeros(n, dtype=bool)
        self.epochs = np.zeros(n, dtype=np.int64)
        self.mse = np.full(n, np.nan)
        self.calm = np.zeros(n, dtype=np.int64)
        self._empty = NO_AGENTS  # started with nothing to fit: done with 0 epochs at the next epoch
        self._work: dict[tuple[int, int], _WorkingSet] = {}  # by (width class, chunk start)
        self._theta: torch.Tensor | None = None

    def __getstate__(self) -> dict:
        self.flush()  # the population's tensors then hold everything
        state = self.__dict__.copy()
        state["_theta"] = None
        return state

    def flush(self, classes=None) -> None:
        """Write working sets (all, or those of some width classes) back to the population's
        tensors, before anyone else reads them."""
        wanted = None if classes is None else {int(c) for c in classes}
        for key in [k for k in self._work if wanted is None or k[0] in wanted]:
            self._work.pop(key).write_back(self, self._theta)

    def start(
        self,
        idx: np.ndarray,
        x: torch.Tensor,
        y: torch.Tensor,
        mask: torch.Tensor,
        lengths: np.ndarray,
        keep_rprop: bool = False,
        own: torch.Tensor | None = None,
    ) -> None:
        """Begin fits for agents ``idx`` on inputs ``x [k, N, in]``, targets ``y [k, N, out]``,
        sample weights ``mask [k, N, 1]`` (0 or 1) whose first ``lengths`` samples are the
        agents' datasets; with a fresh Rprop state, or (``keep_rprop``) the one the agents'
        previous fit ended with, as FANN keeps it inside the network. ``own [k, N, 1]`` marks
        targets that are the net's own outputs at the start (``y`` holds them as computed
        elsewhere; the fit uses its own computation of them)."""
        if len(idx) == 0:
            return
        self.flush(np.unique(width_class(lengths)))  # their classes gain members
        t, width = torch.from_numpy(idx), x.shape[1]
        self.x[t], self.y[t], self.mask[t], self.own[t] = 0.0, 0.0, 0.0, False
        self.x[t, :width], self.y[t, :width], self.mask[t, :width] = x, y, mask
        if own is not None:
            self.own[t, :width] = own
        self.first[idx] = True
        self.length[idx] = lengths
        self.size[idx] = mask.sum(dim=(1, 2)).to(torch.int64).numpy()
        if not keep_rprop:
            fresh = RpropState.fresh(len(idx), self.net.size, self.step_init)
            self.rprop.step[t], self.rprop.prev_grad[t] = fresh.step, fresh.prev_grad
        self.epochs[idx], self.calm[idx], self.mse[idx] = 0, 0, np.nan
        self.active[idx] = self.size[idx] > 0
        self._empty = np.union1d(self._empty, idx[self.size[idx] == 0])

    def epoch(
        self, theta: torch.Tensor, backend: str | None = None, threads: int = 1
    ) -> tuple[np.ndarray, np.ndarray]:
        """One epoch for every fitting agent, on rows of ``theta [n, D]`` (``torch``), or every
        epoch of their fits (``numba``, on ``threads`` threads): ``backend`` (default: the
        one given at construction).

        Returns the agents whose fit ended now and a boolean array, aligned with them, marking
        those whose numbers diverged (NaN or infinity).
        """
        ended, bad = [self._empty], [np.zeros(len(self._empty), dtype=bool)]
        self._empty = NO_AGENTS
        if resolve_backend(backend or self.backend) == "numba" and self.net.outputs == 1:
            try:
                return self._whole_fits(theta, ended, bad, threads)
            except Exception as e:  # a kernel that cannot compile here: the torch path
                _disable_kernel(e)
        active = np.flatnonzero(self.active)
        if len(active):
            self._theta = theta
            classes = width_class(self.length[active])
            for c in np.unique(classes):
                members = active[classes == c]
                chunk = max(1, CHUNK_ELEMENTS // (int(c) * self.net.hidden))
                changed = False
                for j in range(0, len(members), chunk):
                    key = (int(c), j)
                    work = self._work.get(key)
                    if work is None:
                        work = self._work[key] = _WorkingSet(self, theta, members[j : j + chunk])
                    done, diverged = self._epoch(work)
                    if done.any():
                        ended.append(work.idx[done])
                        bad.append(diverged[done])
                        self.active[work.idx[done]] = False
                        changed = True
                if changed:
                    self.flush([c])  # the class's members changed: regroup its chunks next epoch
        return np.concatenate(ended), np.concatenate(bad)

    def _whole_fits(self, theta, ended, bad, threads) -> tuple[np.ndarray, np.ndarray]:
        self.flush()  # the torch path's working sets, if any, back into the arrays
        active = np.flatnonzero(self.active)
        if len(active):
            if not theta.is_contiguous() or theta.dtype != torch.float64:
                raise ValueError("the numba path needs contiguous float64 parameters")
            net = self.net
            diverged = np.zeros(len(self.active), dtype=bool)
            kernel.run_fits(
                active,
                threads,
                self.x.numpy(),
                self.y.numpy(),
                self.mask.numpy(),
                self.length,
                self.size,
                theta.numpy(),
                self.rprop.step.numpy(),
                self.rprop.prev_grad.numpy(),
                self.epochs,
                self.mse,
                self.calm,
                diverged,
                net.inputs,
                net.hidden,
                net.outputs,
                kernel.options(net, self.error, self.rule_name),
                self.mse_scale,
                self.tolerance,
                self.min_epochs_below,
                self.epoch_cap,
                kernel.LANES_BELOW if net.hidden >= kernel.LANES_MIN_UNITS else 0,
            )
            self.active[active] = False
            self.first[active] = False  # the kernel's outputs are the same in any batch
            ended.append(active)
            bad.append(diverged[active])
        return np.concatenate(ended), np.concatenate(bad)

    def _epoch(self, w: _WorkingSet) -> tuple[np.ndarray, np.ndarray]:
        """One Rprop epoch of a working set; returns (fit ended, diverged) aligned with it."""
        out, cache = self.net.forward(w.weights, w.x)
        first = np.flatnonzero(self.first[w.idx])
        if len(first):  # own-output targets from this very forward pass: their error is 0
            rows = torch.from_numpy(first)
            w.y[rows] = torch.where(w.own[rows], out[rows], w.y[rows])
            self.y[w.rows[rows], : w.y.shape[1]] = w.y[rows]
            self.first[w.idx[first]] = False
        diff = (w.y - out).mul_(w.mask)
        mse = (diff * diff).sum(dim=(1, 2)).div_(w.size).mul_(self.mse_scale).numpy()
        signal = (
            diff
            if self.error == "squared"
            else (error_signal(diff, self.error, self.net.squash_output) * w.mask)
        )
        self.net.backward(w.weights, cache, signal.neg_(), w.grads)
        self.rule(w.params, w.grad, w.rprop)

        idx = w.idx
        settled = np.abs(mse - self.mse[idx]) < self.tolerance  # False at the first epoch (NaN)
        self.mse[idx] = mse
        self.epochs[idx] += 1
        self.calm[idx] = np.where(settled, self.calm[idx] + 1, 0)
        bad = ~np.isfinite(mse)
        done = (
            bad
            | (self.calm[idx] >= 2)
            | ((mse < self.tolerance) & (self.epochs[idx] >= self.min_epochs_below))
            | (self.epochs[idx] >= self.epoch_cap)
        )
        if done.any():  # the last step may have overflowed the parameters
            bad |= ~torch.isfinite(w.params).all(dim=1).numpy()
        return done, bad


BACKENDS = ("auto", "numba", "torch")
_KERNEL_OK = [kernel.AVAILABLE]


def resolve_backend(backend: str) -> str:
    """``auto``: the compiled kernel where numba is installed and compiles, else torch; a
    ``numba`` request on a machine without it also runs on torch (with a warning, once)."""
    if backend == "torch":
        return "torch"
    if not _KERNEL_OK[0]:
        if backend == "numba" and kernel.AVAILABLE is False and not _WARNED:
            _WARNED.append(True)
            warnings.warn("numba is not available: fits run on the torch path", stacklevel=3)
        return "torch"
    return "numba"


_WARNED: list[bool] = []


def compiled_or_torch(backend: str, run: Callable[[], None]) -> bool:
    """Run ``run`` (a compiled step) if ``backend`` resolves to numba; False where the caller's
    torch path must run instead (the kernel is missing, not asked for, or fails to compile)."""
    if resolve_backend(backend) != "numba":
        return False
    try:
        run()
    except Exception as e:  # a kernel that cannot compile here: the torch path from now on
        _disable_kernel(e)
        return False
    return True


def _disable_kernel(error: Exception) -> None:
    if isinstance(error, ValueError):
        raise error
    _KERNEL_OK[0] = False
    warnings.warn(f"the numba fit kernel failed ({error!r}): fits run on torch", stacklevel=3)


def outputs(net: MLP, theta: torch.Tensor, idx: np.ndarray, x: torch.Tensor, backend: str):
    """``net``'s outputs ``[k, N, out]`` for agents ``idx`` (rows of ``theta``) on ``x [k, N,
    in]``: on the numba path with the kernel's own arithmetic, so that an agent's outputs never
    depend on which other agents are computed with it."""
    if resolve_backend(backend) == "numba" and theta.is_contiguous() and net.outputs == 1:
        x_np = np.ascontiguousarray(x.numpy())
        out = np.empty((x_np.shape[0], x_np.shape[1], net.outputs))
        lengths = np.full(len(idx), x_np.shape[1], dtype=np.int64)
        opts = kernel.options(net, "squared", "irprop-")
        kernel.forward_agents(
            np.asarray(idx, dtype=np.int64), x_np, lengths, theta.numpy(), out, net.inputs,
            net.hidden, opts,
        )  # fmt: skip
        return torch.from_numpy(out)
    return net.output(theta[torch.from_numpy(np.asarray(idx, dtype=np.int64))], x)


def warm_up() -> None:
    """Compile (or load from numba's cache) every kernel, outside any timing: a fit, the forward
    pass and CACLA's decision step, each once on a tiny network."""
    if not kernel.AVAILABLE:
        return
    net = MLP(4, 3, 1, squash_output=True)
    f = Fitting(net, 1, 4, 0.0, 2, backend="numba")
    ones = torch.ones(1, 4, 4, dtype=torch.float64)
    f.start(np.array([0]), ones, ones[..., :1], ones[..., :1], np.array([4]))
    theta = torch.zeros(1, net.size, dtype=torch.float64)
    f.epoch(theta)
    kernel.forward_agents(
        np.array([0]), ones.numpy(), np.array([4]), theta.numpy(), np.zeros((1, 4, 1)), 4, 3, 0
    )
    row, one = np.ones((1, 4)), np.ones(1)
    kernel.cacla_steps(
        np.array([0]), row, row, one, one, one, one, theta.numpy(), theta.numpy().copy(),
        np.ones(1), np.empty(1), np.empty(1, dtype=bool), 4, 3, 3, 0, kernel.SQUASH, 0.1, 0.1,
        0.5, True,
    )  # fmt: skip
