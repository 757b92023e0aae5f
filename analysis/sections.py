"""The report's sections, in the order a reader meets them: what each says and which table it shows.

Each function turns numbers already computed (:mod:`analysis.keynumbers`, :mod:`analysis.tables`)
or the store's provenance into document blocks (:mod:`analysis.document`); none computes a
statistic or writes a file.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from analysis import defaults, keynumbers
from analysis.document import Block, Code, Details, Image, Section, Table, Text
from analysis.formatting import compress_ints, fmt, fmt_p, key_values, relative
from analysis.load import ResultsStore, Tuning
from analysis.spec import ENVS, HORIZON, display_name
from analysis.tables import CHECKPOINTS

# --- results -----------------------------------------------------------------------------------


def key_numbers_section(key_numbers: pd.DataFrame) -> Section:
    definitions = pd.DataFrame(
        [(c.text, c.definition) for c in keynumbers.CLAIMS], columns=["claim", "definition"]
    )
    return Section(
        "Key numbers: paper vs ours",
        [
            Table(key_numbers),
            Details(
                "Definitions (runs are the unit; 'runs present at e' have an episode e)",
                [Table(definitions)],
            ),
        ],
    )


def figure2_section(png: Path) -> Section:
    best = _by_direction("running minimum on {world}", "running maximum on {world}", ", ")
    axes = ", ".join(f"{spec.display} 0-{spec.paper_episodes}" for spec in ENVS.values())
    return Section(
        "Figure 2, recreated",
        [
            Image(png, "Median (line) and quartiles (band) over runs of best-so-far steps."),
            Text(
                f"Each run's best-so-far steps ({best}) over its exploratory learning episodes; "
                "at each episode the median and the 25th/75th percentiles over the runs that "
                "have that episode (n in the legend; n=a→b when shorter runs leave b runs at the "
                f"end). No interpolation. The x axes are the paper's ({axes}) when the data "
                "reaches them, the data's range otherwise. Curves lying on top of each other "
                "are named in the panel; later curves are dashed or dotted over the first, and "
                "bands are hatched, so that none hides another."
            ),
        ],
    )


def success_section(png: Path) -> Section:
    goals = "; ".join(
        f"{spec.display}: {'it' if i else 'the run'} has {spec.goal_text} at some episode so far"
        for i, spec in enumerate(ENVS.values())
    )
    return Section(
        "Success rate",
        [
            Image(png, "Fraction of runs at the goal so far, 95% Wilson intervals."),
            Text(
                f"{goals}. Over the runs present at each episode, with 95% Wilson score intervals."
            ),
        ],
    )


def statistics_section(
    checkpoints: pd.DataFrame, comparisons: pd.DataFrame, n_resamples: int, seed: int
) -> Section:
    cp, cmp = checkpoints, comparisons
    at_checkpoints = pd.DataFrame(
        {
            **_curve_columns(cp),
            "episode": cp["episode"],
            "n": cp["n"],
            "median best [95% CI]": [
                f"{fmt(m)} [{fmt(lo)}, {fmt(hi)}]"
                for m, lo, hi in zip(cp["median"], cp["ci_lo"], cp["ci_hi"], strict=True)
            ],
            "quartiles": [f"{fmt(a)}-{fmt(b)}" for a, b in zip(cp["q25"], cp["q75"], strict=True)],
            "at goal so far [95% Wilson]": [
                f"{r:.0%} [{lo:.0%}, {hi:.0%}]"
                for r, lo, hi in zip(cp["rate"], cp["rate_lo"], cp["rate_hi"], strict=True)
            ],
        }
    )
    tests = pd.DataFrame(
        {
            "world": cmp["env"],
            "episode": cmp["episode"],
            "NFAC median (n)": [
                f"{fmt(m)} ({n})" for m, n in zip(cmp["median_a"], cmp["n_a"], strict=True)
            ],
            "CACLA median (n)": [
                f"{fmt(m)} ({n})" for m, n in zip(cmp["median_b"], cmp["n_b"], strict=True)
            ],
            "U": cmp["U"].map(fmt),
            "p": cmp["p"].map(fmt_p),
            "p (Holm)": cmp["p_holm"].map(fmt_p),
            "A12 = P(NFAC better)": cmp["a12_better"].map(lambda v: fmt(v, ".2f")),
        }
    )
    if cmp["a"].nunique() > 1 or cmp["b"].nunique() > 1:  # several variants: name the pair
        tests.insert(2, "pair", cmp["a"] + " vs " + cmp["b"])
    better = _by_direction("fewer steps on {world}", "more on {world}", " and ")
    return Section(
        "Statistics over runs",
        [
            Text(
                f"Best-so-far at checkpoint episodes ({', '.join(map(str, CHECKPOINTS))} "
                "where the data has them, plus its last episode). The median's 95% CI is a "
                f"percentile bootstrap over runs (scipy.stats.bootstrap, {n_resamples} "
                f"resamples, seed {seed}); quartiles interpolate linearly."
            ),
            Table(at_checkpoints),
            Text(
                "NFAC vs CACLA at each checkpoint: two-sided Mann-Whitney U over runs "
                "(scipy.stats.mannwhitneyu), p-values Holm-adjusted over every test in this "
                "table, and the Vargha-Delaney effect size A12 = P(a random NFAC run is better "
                f"than a random CACLA run) + P(tie)/2, better meaning {better} (0.5: no effect; "
                "0.56/0.64/0.71: small/medium/large)."
            ),
            Table(tests) if not cmp.empty else Text("No NFAC and CACLA runs to compare."),
        ],
    )


def _by_direction(lower: str, higher: str, sep: str) -> str:
    """One phrase per world, `lower` or `higher` by its direction of better, joined by `sep`:
    the prose follows analysis/spec.py ({world}: its name, {horizon}: the episode cap)."""
    return sep.join(
        (lower if spec.lower_is_better else higher).format(world=spec.display, horizon=HORIZON)
        for spec in ENVS.values()
    )


# --- which algorithm ran -----------------------------------------------------------------------

PRESET_TEXT = {
    "original": "preset=original: the authors' original code as it ran (each action held for "
    "decision_each physics steps, gamma per decision, FANN's Rprop, error function, "
    "convergence rules and derivative clip, the actor's Rprop state kept across episodes, the "
    "lowest-error critic iterate, no actor target where delta <= 0).",
    "default": "preset=default: this platform's own defaults (docs/fidelity.md lists how they "
    "differ from the original code).",
}


def run_presets(store: ResultsStore) -> list[str]:
    """The presets the runs were composed with, from their manifests (a campaign's manifest
    holds one config per run)."""
    found = {
        str(run.get("preset", "default"))
        for manifest in store.manifests
        for run in defaults.runs_of(manifest.data.get("config") or {}).values()
        if isinstance(run, dict) and "agent" in run
    }
    return sorted(found)


def preset_section(store: ResultsStore) -> Section:
    presets = run_presets(store)
    blocks: list[Block] = [Text(PRESET_TEXT.get(p, f"preset={p}")) for p in presets]
    if not presets:
        blocks.append(Text("No manifest records the preset these runs were composed with."))
    blocks.append(
        Text(
            "Where the paper's text and the original code disagree: the paper's eq. 5 also fits "
            "the actor toward its own output u where delta <= 0; the original code has this "
            "term as a switch that is off in every one of its configs. preset=original follows "
            "the code (agent.actor_on_nonpositive=false), preset=default the paper (true). "
            "docs/fidelity.md lists every difference."
        )
    )
    return Section("Which algorithm ran: the preset", blocks)


# --- the runs ----------------------------------------------------------------------------------


def health_section(health: pd.DataFrame) -> Section:
    def diverged(count: int, first: Any) -> str:
        return "0" if count == 0 else f"{count} (first at episode {first})"

    view = pd.DataFrame(
        {
            **_curve_columns(health),
            "runs": health["runs"],
            "episodes per run": _episodes_per_run(health),
            "diverged": [
                diverged(c, f)
                for c, f in zip(health["diverged"], health["first_divergence"], strict=True)
            ],
            "never reached the goal": health["never_reached_goal"],
            "shorter than the longest run": health["shorter_than_longest"],
        }
    )
    never = _by_direction("{horizon}-step ({world})", "best ({world})", " or ")
    return Section(
        "Runs: divergence and failures",
        [
            Text(
                "Every run is kept in every statistic: diverged runs are frozen by the "
                "training code and their rows stay in; runs that never reached the goal "
                f"count at their {never} values."
            ),
            Table(view),
        ],
    )


def data_section(store: ResultsStore, health: pd.DataFrame) -> Section:
    frame = store.frame
    seeds = frame.groupby(["env", "agent", "label"])["seed"].unique()
    overview = pd.DataFrame(
        {
            **_curve_columns(health),
            "runs": health["runs"],
            "seeds": [
                compress_ints(sorted(seeds[key]))
                for key in zip(health["env"], health["agent"], health["label"], strict=True)
            ],
            "episodes per run": _episodes_per_run(health),
        }
    )
    n_runs = int(health["runs"].sum())
    text = f"{len(frame)} rows ({n_runs} runs) from {len(store.files)} results file(s)."
    return Section("Data", [Text(text), Table(overview)])


def _curve_columns(table: pd.DataFrame) -> dict[str, pd.Series]:
    """The first columns of every per-curve table the reader sees: world and curve name."""
    return {"world": table["env"], "curve": table["label"].map(display_name)}


def _episodes_per_run(health: pd.DataFrame) -> list[str]:
    """'120', or '90-120' when the runs of a curve have different lengths."""
    return [
        str(hi) if lo == hi else f"{lo}-{hi}"
        for lo, hi in zip(health["min_episodes"], health["max_episodes"], strict=True)
    ]


def filmstrip_sections(strips: Sequence[tuple[Path, Path]], out_dir: Path) -> list[Section]:
    """The filmstrips copied beside the report, as (copy, original) pairs; none: no section."""
    if not strips:
        return []
    images: list[Block] = [
        Image(
            copy,
            f"{relative(original.parent, out_dir)}: the trained policy, "
            "left to right over one greedy episode",
        )
        for copy, original in strips
    ]
    return [Section("Watch a trained policy", images)]


# --- where the numbers come from ---------------------------------------------------------------


def provenance_section(store: ResultsStore, out_dir: Path) -> Section:
    files = [relative(f, out_dir) for f in store.files]
    blocks: list[Block] = [
        Details(
            f"Results files read ({len(files)}, paths relative to this report)",
            [Code("\n".join(files))],
        )
    ]
    if not store.manifests:
        blocks.append(Text("No manifest.json was found beside these results."))
    for manifest in store.manifests:
        data = manifest.data
        changed = defaults.differences(data.get("config") or {}, data.get("tuned"))
        facts = pd.DataFrame(
            [
                ("config hash", str(data.get("config_hash", "—"))[:12]),
                (
                    "git commit",
                    f"{str(data.get('git_commit') or '—')[:12]}"
                    f"{' (dirty)' if data.get('git_dirty') else ''}",
                ),
                (
                    "versions",
                    ", ".join(
                        f"{k} {v}"
                        for k, v in (data.get("versions") or {}).items()
                        if k in ("mujoco", "torch", "numpy", "nfac-platform")
                    ),
                ),
                ("host", str(data.get("hostname", "—"))),
            ],
            columns=["manifest", "value"],
        )
        inner: list[Block] = [Table(facts)]
        if changed.empty:
            inner.append(Text("No setting differs from the defaults (nfac/config/settings.py)."))
        else:
            inner += [
                Text("Settings that differ from the defaults (nfac/config/settings.py):"),
                Table(changed.astype(str)),
            ]
        inner.append(Details("The full manifest", [Table(key_values(data))]))
        blocks.append(Section(relative(manifest.path, out_dir), inner, level=3))
    return Section("Provenance", blocks)


def tuning_sections(tunings: Sequence[tuple[Tuning, list[Path]]], out_dir: Path) -> list[Section]:
    """One section per tuning output, as (tuning, its plots copied beside the report) pairs."""
    sections = []
    for tuning, plots in tunings:
        blocks: list[Block] = [
            Text(f"From {relative(tuning.path, out_dir)}."),
            Details("The tuning summary", [Table(key_values(tuning.summary))]),
        ]
        images: list[Block] = [Image(plot, plot.stem.replace("_", " ")) for plot in plots]
        sections.append(Section("Tuning", blocks + images))
    return sections
