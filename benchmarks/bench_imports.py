"""What importing the settings and composing a run cost, each in a fresh process.

    .venv/bin/python benchmarks/bench_imports.py [--repeats 5]

For each repeat, one fresh interpreter times ``import nfac.config``, then one
``nfac.config.compose("nfac", "acrobot")`` call (the first, so Hydra's import is in it), and
lists which heavy libraries each step loaded; another times ``import analysis`` alone. Prints
the median and the minimum of the repeats (the machine is shared: the minimum is the cleaner
figure). ``python -X importtime -c "import nfac.config"`` gives the per-module breakdown.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys

HEAVY = ("torch", "optuna", "numba", "mujoco", "gymnasium", "hydra", "pandas", "nfac.tune")

PROBE = """
import json, sys, time
heavy = {heavy!r}
def loaded():
    return [m for m in heavy if m in sys.modules]
t = time.perf_counter()
import nfac.config
t_import = time.perf_counter() - t
after_import = loaded()
t = time.perf_counter()
nfac.config.compose("nfac", "acrobot")
t_compose = time.perf_counter() - t
print(json.dumps({{"import": t_import, "compose": t_compose, "after_import": after_import,
                  "after_compose": loaded()}}))
"""

ANALYSIS = """
import json, sys, time
t = time.perf_counter()
import analysis
print(json.dumps({{"import": time.perf_counter() - t,
                  "loaded": [m for m in {heavy!r} if m in sys.modules]}}))
"""


def probe(code: str) -> dict:
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return json.loads(out.stdout.splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    runs = [probe(PROBE.format(heavy=HEAVY)) for _ in range(args.repeats)]
    loads = [probe(ANALYSIS.format(heavy=HEAVY)) for _ in range(args.repeats)]
    for name, times in (
        ("import nfac.config", [r["import"] for r in runs]),
        ("nfac.config.compose(...) (first call)", [r["compose"] for r in runs]),
        ("import analysis", [r["import"] for r in loads]),
    ):
        print(
            f"{name:40s} median {statistics.median(times):6.3f} s, min {min(times):6.3f} s "
            f"({args.repeats} fresh processes)"
        )
    print(f"loaded by import nfac.config: {', '.join(runs[0]['after_import']) or 'none of them'}")
    print(f"loaded by the first compose:  {', '.join(runs[0]['after_compose']) or 'none of them'}")
    print(f"loaded by import analysis:    {', '.join(loads[0]['loaded']) or 'none of them'}")
    print(f"(of {', '.join(HEAVY)})")


if __name__ == "__main__":
    main()
