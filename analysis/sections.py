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
from analysis.document import Block, Code, Details, Image, Note, Section, Table, Text
from analysis.formatting import (
    compress_ints,
    fmt,
    fmt_interval,
    fmt_p,
    fmt_score,
    key_values,
    relative,
)
from analysis.keynumbers import PAPER_RUNS
from analysis.load import ResultsStore, Tuning
from analysis.spec import HORIZON, EnvSpec, display_name, worlds_in
from analysis.tables import CHECKPOINTS

# --- what ran, in one line; what is missing ------------------------------------------------------


def subtitle(store: ResultsStore) -> str:
    """What the numbers below come from, before any of them: the campaigns (or runs), the runs
    per curve against the paper's 150, the episodes per world against the paper's, the preset.
    Without it "paper 151 / ours 47" reads as a faster agent, not as 16 short runs."""
    frame = store.frame
    runs = frame.groupby(["env", "agent", "label"])["seed"].nunique()
    lo, hi = int(runs.min()), int(runs.max())
    per_curve = f"{lo if lo == hi else f'{lo}-{hi}'} runs per curve (the paper: {PAPER_RUNS})"
    last = frame.groupby("env")["episode"].max()
    episodes = ", ".join(
        f"{spec.display} {last[spec.name]} episodes"
        + (f" (the paper: {spec.paper_episodes})" if spec.paper_episodes else "")
        for spec in worlds_in(frame["env"])
    )
    presets = run_presets(store)
    preset = (
        f"preset={presets[0]}"
        if len(presets) == 1
        else f"presets {', '.join(presets)}"
        if presets
        else "preset not recorded"
    )
    parts = [_what_ran(store), per_curve, episodes, preset]
    variants = sorted(v for v in frame["variant"].unique() if v)
    if frame.groupby("agent")["variant"].nunique().max() > 1:
        parts.append(f"{len(variants)} variants side by side: {'; '.join(variants)}")
    return ". ".join(parts) + "."


def _what_ran(store: ResultsStore) -> str:
    campaigns = [
        str(m.data["config"].get("name", "?"))
        for m in store.manifests
        if isinstance((m.data.get("config") or {}).get("runs"), dict)
    ]
    parts = []
    if campaigns:  # one name once: two variants of one campaign are "campaign quick (2)"
        counts = {name: campaigns.count(name) for name in dict.fromkeys(campaigns)}
        names = ", ".join(f"{n} ({c})" if c > 1 else n for n, c in counts.items())
        parts.append(f"Campaign{'s' if len(campaigns) > 1 else ''} {names}")
    runs = len(store.manifests) - len(campaigns)
    if runs:
        parts.append(f"{runs} nfac-train run director{'ies' if runs > 1 else 'y'}")
    if not store.manifests:
        files = len(store.files)
        parts.append(f"{files} results file{'s' if files > 1 else ''} without a manifest")
    return " and ".join(parts)


def unfinished_notes(store: ResultsStore, out_dir: Path) -> list[Note]:
    """One note per campaign that is not all there (still running, stopped or failed part-way):
    its numbers are those of the runs that finished, and the reader is told so first."""
    return [
        Note(c.text(relative(c.path, out_dir)) + ". The numbers below are of the finished runs.")
        for c in store.coverage
        if not c.finished
    ]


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


def figure2_section(png: Path, worlds: Sequence[EnvSpec]) -> Section:
    best = _by_direction(worlds, "running minimum on {world}", "running maximum on {world}", ", ")
    axes = ", ".join(
        f"{spec.display} 0-{spec.paper_episodes}" for spec in worlds if spec.paper_episodes
    )
    axes = axes or "none of these worlds is the paper's"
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


def success_section(png: Path, worlds: Sequence[EnvSpec]) -> Section:
    goals = "; ".join(
        f"{spec.display}: {'it' if i else 'the run'} has {spec.goal_text} at some episode so far"
        for i, spec in enumerate(worlds)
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
    checkpoints: pd.DataFrame,
    comparisons: pd.DataFrame,
    variants: pd.DataFrame,
    n_resamples: int,
    seed: int,
    worlds: Sequence[EnvSpec],
) -> Section:
    cp = checkpoints
    at_checkpoints = pd.DataFrame(
        {
            **_curve_columns(cp),
            "episode": cp["episode"],
            "n": cp["n"],
            "median best [95% CI]": [
                f"{fmt(m)} {fmt_interval(lo, hi)}"
                for m, lo, hi in zip(cp["median"], cp["ci_lo"], cp["ci_hi"], strict=True)
            ],
            "quartiles": [f"{fmt(a)}-{fmt(b)}" for a, b in zip(cp["q25"], cp["q75"], strict=True)],
            "at goal so far [95% Wilson]": [
                f"{r:.0%} [{lo:.0%}, {hi:.0%}]"
                for r, lo, hi in zip(cp["rate"], cp["rate_lo"], cp["rate_hi"], strict=True)
            ],
        }
    )
    better = _by_direction(worlds, "fewer steps on {world}", "more on {world}", " and ")
    blocks: list[Block] = [
        Text(
            f"Best-so-far at checkpoint episodes ({', '.join(map(str, CHECKPOINTS))} "
            "where the data has them, plus its last episode). The median's 95% CI is a "
            f"percentile bootstrap over runs (scipy.stats.bootstrap, {n_resamples} "
            f"resamples, seed {seed}), rounded outwards to whole steps; quartiles interpolate "
            "linearly."
        ),
        Table(at_checkpoints),
        Text(
            "NFAC vs CACLA at each checkpoint (each variant against the same variant where "
            "both agents have it): two-sided Mann-Whitney U over runs "
            "(scipy.stats.mannwhitneyu), p-values Holm-adjusted over every test in this "
            "table, and the Vargha-Delaney effect size A12 = P(a random NFAC run is better "
            f"than a random CACLA run) + P(tie)/2, better meaning {better} (0.5: no effect; "
            "0.56/0.64/0.71: small/medium/large)."
        ),
        _tests(comparisons, "NFAC", "CACLA")
        if not comparisons.empty
        else Text("No NFAC and CACLA runs to compare."),
    ]
    if not variants.empty:
        blocks += [
            Text(
                "Between variants of one agent, at each checkpoint: the same tests (Holm-adjusted "
                "over every test in this table), A12 = P(a random run of the first variant is "
                "better than a random run of the second) + P(tie)/2."
            ),
            _tests(variants, "first", "second"),
        ]
    return Section("Statistics over runs", blocks)


def _tests(cmp: pd.DataFrame, a: str, b: str) -> Table:
    """A table of curve-vs-curve tests (:func:`analysis.tables.pair_tests`); the pair is named
    when the table holds several."""
    tests = pd.DataFrame(
        {
            "world": cmp["env"],
            "episode": cmp["episode"],
            f"{a} median (n)": [
                f"{fmt(m)} ({n})" for m, n in zip(cmp["median_a"], cmp["n_a"], strict=True)
            ],
            f"{b} median (n)": [
                f"{fmt(m)} ({n})" for m, n in zip(cmp["median_b"], cmp["n_b"], strict=True)
            ],
            "U": cmp["U"].map(fmt),
            "p": cmp["p"].map(fmt_p),
            "p (Holm)": cmp["p_holm"].map(fmt_p),
            f"A12 = P({a} better)": cmp["a12_better"].map(lambda v: fmt(v, ".2f")),
        }
    )
    if cmp["a"].nunique() > 1 or cmp["b"].nunique() > 1 or a == "first":
        names = cmp["a"].map(display_name) + " vs " + cmp["b"].map(display_name)
        tests.insert(2, "pair", names)
    return Table(tests)


def _by_direction(worlds: Sequence[EnvSpec], lower: str, higher: str, sep: str) -> str:
    """One phrase per world, `lower` or `higher` by its direction of better, joined by `sep`:
    the prose follows analysis/spec.py ({world}: its name, {horizon}: the episode cap)."""
    return sep.join(
        (lower if spec.lower_is_better else higher).format(world=spec.display, horizon=HORIZON)
        for spec in worlds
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


def health_section(health: pd.DataFrame, worlds: Sequence[EnvSpec]) -> Section:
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
    never = _by_direction(worlds, "{horizon}-step ({world})", "best ({world})", " or ")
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


def data_section(store: ResultsStore, health: pd.DataFrame, out_dir: Path) -> Section:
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
    blocks: list[Block] = [Text(text), Table(overview)]
    if frame.groupby("agent")["variant"].nunique().max() > 1:
        blocks += [
            Text(
                "Variants: what distinguishes the runs (the label given on the command line, or "
                "the one recorded in the manifest), and where they are."
            ),
            Table(_variant_sources(store, out_dir)),
        ]
    return Section("Data", blocks)


def _variant_sources(store: ResultsStore, out_dir: Path) -> pd.DataFrame:
    homes: dict[str, dict[str, None]] = {}
    for file, name in zip(store.files, store.variants, strict=True):
        home = file.parent.parent if file.parent.name == "chunks" else file.parent
        homes.setdefault(name, {})[relative(home, out_dir)] = None
    rows = [(name or "(none)", ", ".join(dirs)) for name, dirs in sorted(homes.items())]
    return pd.DataFrame(rows, columns=["variant", "from"])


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


MIN_TRIALS_FOR_IMPORTANCES = 10  # fewer completed trials say nothing about importances


def completed_trials(summary: dict[str, Any]) -> int:
    trials = summary.get("trials")
    return int(trials.get("complete", 0)) if isinstance(trials, dict) else 0


def importances_shown(summary: dict[str, Any]) -> bool:
    """Parameter importances are estimated from the completed trials; from a handful of them
    they are noise, shown as if they were a finding."""
    return completed_trials(summary) >= MIN_TRIALS_FOR_IMPORTANCES


def tuning_headline(summary: dict[str, Any]) -> str:
    """The study's outcome in one line: did the exported trial beat the defaults on fresh
    seeds (``the defaults won on fresh seeds: 39.8 vs 38.8``)?"""
    who = f"{summary.get('agent', '?')} on {summary.get('env', '?')}"
    done = completed_trials(summary)
    budget = (summary.get("trials") or {}).get("budget", "?")
    head = f"Tuning {who} ({done} of {budget} trials completed)"
    if summary.get("finished") is False:
        return f"{head}: unfinished, so nothing was re-evaluated or exported yet; rerun nfac-tune"
    maximise = "maximised" in str(summary.get("objective", ""))
    exported, base = summary.get("exported") or {}, summary.get("baseline") or {}
    if exported.get("fresh_score") is None:
        return f"{head}: no trial was re-evaluated on fresh seeds, so none can be said to win"
    rivals = [
        r for r in summary.get("reevaluated") or [] if not r.get("baseline") and "fresh_score" in r
    ]
    if base.get("fresh_score") is None:
        (score,) = fmt_score(exported["fresh_score"])
        return f"{head}: trial {exported.get('trial')} scored {score} on fresh seeds (no baseline)"
    if exported.get("trial") == base.get("trial"):
        if not rivals:
            return f"{head}: the defaults were exported; no other trial was re-evaluated"
        pick = max if maximise else min
        rival = pick(rivals, key=lambda r: r["fresh_score"])
        ours, theirs = fmt_score(base["fresh_score"], rival["fresh_score"])
        return (
            f"{head}: the defaults won on fresh seeds: {ours} vs {theirs} "
            f"(trial {rival['trial']}, the best of the others re-evaluated)"
        )
    ours, theirs = fmt_score(exported["fresh_score"], base["fresh_score"])
    if exported["fresh_score"] == base["fresh_score"]:
        return f"{head}: trial {exported.get('trial')} tied the defaults on fresh seeds: {ours}"
    return (
        f"{head}: trial {exported.get('trial')} beat the defaults on fresh seeds: "
        f"{ours} vs {theirs}"
    )


def tuning_sections(tunings: Sequence[tuple[Tuning, list[Path]]], out_dir: Path) -> list[Section]:
    """One section per tuning output, as (tuning, its plots copied beside the report) pairs."""
    sections = []
    for tuning, plots in tunings:
        summary = tuning.summary
        shown = summary
        blocks: list[Block] = [
            Text(f"{tuning_headline(summary)}."),
            Text(f"From {relative(tuning.path, out_dir)}."),
        ]
        if not importances_shown(summary):
            shown = {k: v for k, v in summary.items() if k != "importances"}
            plots = [p for p in plots if "importance" not in p.stem]
            blocks.append(
                Text(
                    f"Parameter importances are not shown: {completed_trials(summary)} completed "
                    f"trials are too few to estimate them ({MIN_TRIALS_FOR_IMPORTANCES} or more)."
                )
            )
        blocks.append(Details("The tuning summary", [Table(key_values(shown))]))
        images: list[Block] = [Image(plot, plot.stem.replace("_", " ")) for plot in plots]
        sections.append(Section("Tuning", blocks + images))
    return sections
