"""Variants side by side: runs that differ in config are kept apart by the label their manifest
records (or one given on the command line), drawn and tested against each other; one variant
keeps Figure 2's three curves; an unfinished campaign says so."""

from __future__ import annotations

import re
from pathlib import Path

import pandas as pd
import pytest

from analysis.cli import main, sources
from analysis.figures import draw_figure2
from analysis.load import ResultsError, load_results, load_store
from analysis.tables import variant_table
from tests.helpers.synthetic import first_success_steps, run_frame, write_campaign, write_run


def run_config(agent: str, env: str, seeds: int, episodes: int, **agent_settings) -> dict:
    """A campaign run's config as nfac.campaign records it (the keys the analysis reads)."""
    return {
        "agent": {"name": agent, **agent_settings},
        "env": {"name": env},
        "seed": 0,
        "population": seeds,
        "episodes": episodes,
        "preset": "original",
        "threads": 1,
        "progress": False,
    }


def campaign_manifest(name: str, label: str | None, seeds: int = 4, **cacla) -> dict:
    runs = {
        "nfac-acrobot": run_config("nfac", "acrobot", seeds, 60),
        "cacla-acrobot": run_config("cacla", "acrobot", seeds, 60, **cacla),
    }
    config = {"name": name, "chunk_size": seeds, "runs": runs}
    data = {"config": config, "config_hash": f"{abs(hash(str(config))):016x}", "seeds": [0]}
    if label is not None:
        data["variant"] = {"label": label, "campaign": name, "settings": {}}
    return data


def chunks(cacla_first: int, seeds: int = 4) -> list[pd.DataFrame]:
    """NFAC first at the goal at episode 10 + seed; CACLA at `cacla_first` + seed."""
    out = []
    for agent, first in (("nfac", 10), ("cacla", cacla_first)):
        out.append(
            pd.concat(
                run_frame(agent, "acrobot", s, first_success_steps(60, first + s, 300, "acrobot"))
                for s in range(seeds)
            )
        )
    return out


@pytest.fixture
def two_campaigns(tmp_path: Path) -> tuple[Path, Path]:
    """runs/quick and runs/mine: the same seeds, CACLA's actor rate changed in the second (and
    its runs at the goal from episode 20, not 52)."""
    a = write_campaign(tmp_path / "quick", chunks(52), campaign_manifest("quick", "quick"))
    label = "quick, cacla.agent.alpha_actor=0.05"
    b = write_campaign(
        tmp_path / "mine", chunks(20), campaign_manifest("quick", label, alpha_actor=0.05)
    )
    return a, b


def test_two_campaigns_that_differ_in_config_load_as_two_variants(two_campaigns) -> None:
    frame = load_results(list(two_campaigns))
    assert sorted(frame["label"].unique()) == [
        "cacla (quick)",
        "cacla (quick, cacla.agent.alpha_actor=0.05)",
        "nfac (quick)",
        "nfac (quick, cacla.agent.alpha_actor=0.05)",
    ]
    assert frame.groupby("label")["seed"].nunique().eq(4).all()  # no run pooled into another


def test_one_variant_keeps_the_papers_three_curves(two_campaigns) -> None:
    frame = load_results(two_campaigns[0])
    assert sorted(frame["label"].unique()) == ["cacla", "nfac"]
    assert set(frame["variant"]) == {"quick"}
    legend = [t.get_text() for t in draw_figure2(frame).axes[0].get_legend().get_texts()]
    assert legend == ["NFAC (n=4)", "CACLA (n=4)"]


def test_labels_given_for_paths_name_the_variants(two_campaigns) -> None:
    a, b = two_campaigns
    frame = load_results({"untuned": a, "tuned": b})
    assert sorted(frame["label"].unique()) == [
        "cacla (tuned)",
        "cacla (untuned)",
        "nfac (tuned)",
        "nfac (untuned)",
    ]
    # the command line's label=path, and an existing path with "=" in its name stays a path
    odd = b.parent / "0-campaign.seeds=4"
    b.rename(odd)
    assert sources(["untuned=" + str(a), str(odd)]) == [("untuned", str(a)), (None, str(odd))]


def test_the_same_variant_twice_is_a_duplicate_that_says_how_to_compare(tmp_path: Path) -> None:
    manifest = campaign_manifest("quick", "quick")
    write_campaign(tmp_path / "a", chunks(40), manifest)
    write_campaign(tmp_path / "b", chunks(40), manifest)
    with pytest.raises(ResultsError, match=r"stored twice .*nfac-report a=DIR b=DIR"):
        load_results([tmp_path / "a", tmp_path / "b"])


def test_results_written_before_labels_get_one_from_their_manifest(tmp_path: Path) -> None:
    # campaigns: the name; two of one name whose runs differ are told apart by config hash
    a = campaign_manifest("quick", None)
    b = campaign_manifest("quick", None, alpha_actor=0.05)
    write_campaign(tmp_path / "a", chunks(40), a)
    write_campaign(tmp_path / "b", chunks(20), b)
    labels = sorted(load_results([tmp_path / "a", tmp_path / "b"])["variant"].unique())
    assert labels == sorted(f"quick, config {m['config_hash'][:8]}" for m in (a, b))
    # an nfac-train run: its preset and the settings an override changed
    run = {"agent": {"name": "cacla", "gamma": 0.9}, "env": {"name": "acrobot"}, "seed": 0}
    write_run(tmp_path / "r1", run_frame("cacla", "acrobot", 0, [500, 300]), {"config": run})
    plain = {**run, "agent": {"name": "cacla"}}
    write_run(tmp_path / "r2", run_frame("cacla", "acrobot", 0, [500, 400]), {"config": plain})
    frame = load_results([tmp_path / "r1", tmp_path / "r2"])
    assert sorted(frame["label"].unique()) == ["cacla", "cacla (agent.gamma=0.9)"]


def test_same_label_and_config_on_other_seeds_pools_into_one_curve(tmp_path: Path) -> None:
    manifest = campaign_manifest("quick", "quick")
    write_campaign(tmp_path / "a", chunks(40), manifest)
    later = [c.assign(seed=c["seed"] + 4) for c in chunks(40)]
    write_campaign(tmp_path / "b", later, {**manifest, "config_hash": "other seeds"})
    frame = load_results([tmp_path / "a", tmp_path / "b"])
    assert sorted(frame["label"].unique()) == ["cacla", "nfac"]
    assert frame.groupby("label")["seed"].nunique().eq(8).all()


def test_variants_are_tested_against_each_other(two_campaigns) -> None:
    table = variant_table(load_results(list(two_campaigns)))
    cacla = table[table["a"].str.startswith("cacla")]
    assert set(zip(cacla["a"], cacla["b"], strict=True)) == {
        ("cacla (quick)", "cacla (quick, cacla.agent.alpha_actor=0.05)")
    }
    first = cacla.sort_values("episode").iloc[0]  # episode 50: only the fast variant at its goal
    assert first["episode"] == 50 and first["n_a"] == first["n_b"] == 4
    assert first["a12_better"] == 0.0 and first["median_a"] == 500 and first["median_b"] == 300
    nfac = table[table["a"].str.startswith("nfac")]
    assert (nfac["a12_better"] == 0.5).all()  # the same NFAC runs in both: no effect


def test_the_report_puts_variants_side_by_side(two_campaigns, tmp_path: Path) -> None:
    a, b = two_campaigns
    out = tmp_path / "report"
    assert main([f"untuned={a}", f"fast={b}", "-o", str(out), "--resamples", "50"]) == 0
    html = (out / "report.html").read_text()
    markdown = (out / "report.md").read_text()
    for name in ("CACLA (untuned)", "CACLA (fast)", "NFAC (untuned)", "NFAC (fast)"):
        assert f"| {name} |" in markdown  # in the key numbers and the statistics
    assert "Between variants of one agent" in html
    assert "| CACLA (fast) vs CACLA (untuned) |" in markdown
    keys = pd.read_csv(out / "data" / "key_numbers.csv")
    goal = keys[keys["claim"].str.startswith("Acrobot: first episode")]
    assert set(goal["curve"]) == {
        "NFAC (fast)",
        "NFAC (untuned)",
        "CACLA (fast)",
        "CACLA (untuned)",
    }
    assert set(goal["paper"].astype(str)) == {
        "151",
        "544",
    }  # the paper's number beside each variant
    assert "2 variants side by side: fast; untuned" in html
    assert "Campaigns quick (2). " in markdown  # two variants of one campaign, named once


def test_an_unfinished_campaign_says_how_much_of_it_is_there(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    manifest = campaign_manifest("quick", "quick", seeds=8)  # 2 runs x 8 seeds defined
    root = write_campaign(tmp_path / "c", [c[c["seed"] < 4] for c in chunks(40)], manifest)
    (root / "checkpoints").mkdir()
    (root / "checkpoints" / "nfac-acrobot-004-007.npz").write_bytes(b"")
    (store_coverage,) = load_store(root).coverage
    assert (store_coverage.runs, store_coverage.runs_expected) == (8, 16)
    assert main([str(root), "--resamples", "20"]) == 0
    err = capsys.readouterr().err
    assert "campaign quick" in err and "unfinished: 8 of 16 runs (50% of its agent-episodes)" in err
    html = (root / "report" / "report.html").read_text()
    note = re.search(r'<p class="note">([^<]*)</p>', html)
    assert (
        note and "8 of 16 runs" in note.group(1) and "1 chunk(s) stopped mid-way" in note.group(1)
    )
    assert html.index('class="note"') < html.index("Key numbers")
    # all of it there: no note
    full = write_campaign(tmp_path / "full", chunks(40), campaign_manifest("quick", "quick"))
    assert load_store(full).coverage[0].finished
    assert main([str(full), "--resamples", "20"]) == 0
    assert 'class="note"' not in (full / "report" / "report.html").read_text()
