"""Whole Rprop fits compiled with numba: one call runs every epoch of a fit, for many agents.
This module drives them (options, threads, warm-up); the compiled code is ``nfac.engine.compiled``.

Per agent, every epoch is one pass over that agent's own samples (its dataset is a few KB and
stays in cache) that computes the forward pass, the error, the gradient and then the Rprop
update, with the same rules and switches as the torch path (``nfac.engine.fit``): ``irprop-`` and
``fann``, the squared and tanh error functions, FANN's convergence bookkeeping,
``clip_derivative`` and LeCun units. Agents are independent, so a call over several agents
splits them across threads (``threads``), each agent computed by one thread from start to end.
Loops run over the samples (SIMD lanes over samples), except on datasets shorter than
``LANES_BELOW`` in networks of ``LANES_MIN_UNITS`` hidden units or more, where they run over the
hidden units (``_epoch_units``): at 13-40 samples a loop over samples is mostly set-up.

What holds numerically (tested in ``tests/test_kernel.py``):

- a given agent's fit is a function of that agent's data, parameters and Rprop state only: the
  same in a population of any size, in any order, on any number of threads, bit for bit (each
  agent is one thread's sequential loop over its own copy of its data);
- the two layouts sum in different orders, so their fits agree to the last bits, not bitwise;
  which one a fit uses depends only on its own dataset's length and its network. Each sum's
  order is written out in ``nfac.engine.compiled`` (not left to LLVM), so a fit's numbers do not
  depend on how numba compiled it (from its cache or not, inlined or not);
- against the torch path the arithmetic differs in the last bits: sums are taken in another
  order, the sigmoid's exp is the kernel's own (Cephes' rational form, within ~1e-15 relative
  of torch's), and a tanh output is 2 sigmoid(2y) - 1. Rprop only reads gradient signs, so the
  fits stay together: on the tested cases (every switch, 30 epochs) the epochs are the same,
  the MSE agrees within 1e-13 relative and the weights within 1e-12 (in practice they were
  bitwise equal). They can part when a last bit flips a comparison (a gradient's sign near 0,
  an MSE change right at the tolerance); from then on the two paths train different but
  equally valid agents, so results are reproducible per path, not across paths.

The kernel holds no state: arrays in, arrays out (the caller's numpy views of its tensors), so
nothing compiled lives in a run's state, and a saved run (``nfac.store.checkpoint``) resumes on
either path.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np

from nfac.engine.compiled import AVAILABLE, CLIPPED, FANN_RULE, LECUN, SQUASH, TANH_ERROR

if AVAILABLE:
    from nfac.engine.compiled import cacla_steps as cacla_steps  # CACLA's compiled decisions
    from nfac.engine.compiled import fit_agents
    from nfac.engine.compiled import forward_agents as forward_agents  # nfac.engine.fit's outputs

# datasets shorter than LANES_BELOW fit with the hidden units in the SIMD lanes (``_epoch_units``),
# in networks of LANES_MIN_UNITS hidden units or more (the actor's 5 units pad to 8): measured
# crossovers in benchmarks/RESULTS.md. Read by nfac.engine.fit at every call, so a benchmark can
# set LANES_BELOW = 0 (never) to time the sample-major layout from the same state.
LANES_BELOW, LANES_MIN_UNITS = 44, 16


def options(net, error: str, rule: str) -> int:
    return (
        SQUASH * net.squash_output
        + LECUN * net.lecun
        + CLIPPED * net.clip_derivative
        + TANH_ERROR * (error == "tanh")
        + FANN_RULE * (rule == "fann")
    )


_POOLS: dict[int, ThreadPoolExecutor] = {}  # module state, never a run's: a run saves without it


def _pool(threads: int) -> ThreadPoolExecutor:
    if threads not in _POOLS:
        _POOLS[threads] = ThreadPoolExecutor(threads, thread_name_prefix="nfac-fit")
    return _POOLS[threads]


def run_fits(idx: np.ndarray, threads: int, *args) -> None:
    """``fit_agents`` over ``idx``, one agent at a time per thread (dynamic: fits differ in
    length), the longest datasets first."""
    if threads <= 1 or len(idx) <= 1:
        fit_agents(idx, *args)
        return
    length = args[3]
    order = idx[np.argsort(-length[idx], kind="stable")]
    list(_pool(threads).map(lambda p: fit_agents(np.array([p]), *args), order))
