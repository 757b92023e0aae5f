"""How large the linear critic's outputs and targets get under ``preset=original``: the measurement
behind docs/fidelity.md's decision on FANN's clip of a neuron's input sum at +-150 / steepness.

Run: python benchmarks/critic_range.py [--worlds cartpole acrobot] [--seeds 0 1 2]
     [--episodes 15 30] [--backend torch]

FANN 2.2.0 clips every neuron's input sum at +-150 / steepness before its activation, so a linear
output (steepness 1) never leaves [-150, 150]; the engine's does not clip. For each world, NFAC
with ``preset=original`` trains each seed alone (the first ``--episodes`` value on the first world,
and so on) on the torch fit path, where every epoch of every fit is a Python call: the critic's
forward pass is wrapped to record the largest |output| it computes in any epoch of any fit (and in
the targets' bootstraps), and the critic fit's start the largest |target|. If neither passes 150,
the clip never acts on these runs and FANN's fits and the engine's are the same fits.
``--backend numba`` trains on the compiled kernel, whose epochs are not visible from Python:
then only the targets and the critic's values at its bootstraps (after each fit) are recorded,
which is cheap enough for longer runs.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from nfac.config import compose
from nfac.engine.agents import nfac as nfac_agent
from nfac.engine.fit import Fitting
from nfac.engine.nets import MLP
from nfac.engine.population import PopulationRun
from nfac.engine.threads import limit_threads

FANN_OUTPUT_LIMIT = 150.0  # a linear output at steepness 1: its sum clipped at 150 / 1


class Peaks:
    """Largest |critic output| and |critic target| seen, wrapping the engine's two entry points."""

    def __init__(self):
        self.output = self.target = 0.0
        self._forward, self._start, self._outputs = MLP.forward, Fitting.start, nfac_agent.outputs
        peaks = self

        def forward(net, w, x):
            y, cache = peaks._forward(net, w, x)
            if not net.squash_output and y.numel():
                peaks.output = max(peaks.output, float(y.abs().max()))
            return y, cache

        def start(fit, idx, x, y, mask, lengths, **kwargs):
            if not fit.net.squash_output and len(idx):
                peaks.target = max(peaks.target, float((y * mask).abs().max()))
            return peaks._start(fit, idx, x, y, mask, lengths, **kwargs)

        def outputs(net, theta, idx, x, backend):  # the bootstraps' values, on either path
            y = peaks._outputs(net, theta, idx, x, backend)
            if not net.squash_output and y.numel():
                peaks.output = max(peaks.output, float(y.abs().max()))
            return y

        MLP.forward, Fitting.start, nfac_agent.outputs = forward, start, outputs

    def reset(self) -> None:
        self.output = self.target = 0.0


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--worlds", nargs="+", default=["cartpole", "acrobot"])
    p.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    p.add_argument("--episodes", nargs="+", type=int, default=[15, 30], help="per world")
    p.add_argument("--backend", choices=["torch", "numba"], default="torch")
    args = p.parse_args()
    limit_threads()
    peaks = Peaks()
    seen = "in fits" if args.backend == "torch" else "at bootstraps"
    print(f"NFAC, preset=original, {args.backend} fit path; FANN's linear output limit:"
          f" {FANN_OUTPUT_LIMIT}")  # fmt: skip
    print(f"{'world':>9} {'seed':>4} {'episodes':>8} {'max |V| ' + seen:>19} {'max |target|':>12}"
          f" {'best steps':>10} {'CPU s':>6}")  # fmt: skip
    for world, episodes in zip(args.worlds, args.episodes, strict=False):
        for seed in args.seeds:
            cfg = compose("nfac", world, f"seed={seed}", "population=1", f"episodes={episodes}",
                          "progress=false", "preset=original",
                          f"agent.fit_backend={args.backend}")  # fmt: skip
            peaks.reset()
            start = time.process_time()
            df = PopulationRun(cfg).run()
            cpu = time.process_time() - start
            best = df.best.iloc[-1]
            print(f"{world:>9} {seed:>4} {episodes:>8} {peaks.output:19.3f} {peaks.target:12.3f}"
                  f" {best:>10} {cpu:6.1f}")  # fmt: skip
            assert np.isfinite(peaks.output)


if __name__ == "__main__":
    main()
