"""Figures that do not mislead and a report a reader finishes: seaborn's bands are the report's
quartiles, coinciding curves are named, success panels have their own titles, and the report
leads with results, keeps provenance short and relative, and embeds filmstrips."""

from __future__ import annotations

import hashlib
import json
import re
from pathlib import Path

import numpy as np
import pandas as pd

from analysis.cli import main
from analysis.curves import quantile_curves, success_curves
from analysis.defaults import differences
from analysis.figures import draw_figure2, draw_success
from analysis.load import check_frame
from tests.helpers.synthetic import first_success_steps, run_frame, write_campaign, write_run


def frames() -> pd.DataFrame:
    parts = []
    for agent in ("nfac", "cacla", "random"):
        for seed in range(5):
            parts.append(run_frame(agent, "acrobot", seed, [500] * 40))  # all three at 500
            first = {"nfac": 10 + seed, "cacla": 20 + 2 * seed, "random": 10**6}[agent]
            steps = first_success_steps(60, first, 100 + 30 * seed, "cartpole")
            parts.append(run_frame(agent, "cartpole", seed, steps))
    return check_frame(pd.concat(parts))


def test_figure2_lines_are_the_medians_and_coinciding_curves_are_named():
    frame = frames()
    fig = draw_figure2(frame)
    acrobot, cartpole = fig.axes[:2]
    assert [t.get_text() for t in acrobot.texts] == ["NFAC, CACLA and Random all at 500"]
    lines = [ln for ln in cartpole.get_lines() if ln.get_label() and len(ln.get_xdata()) > 2]
    want = quantile_curves(frame).query("env == 'cartpole' and agent == 'nfac'")
    np.testing.assert_array_equal(lines[0].get_xdata(), want["episode"])
    np.testing.assert_allclose(lines[0].get_ydata(), want["median"])
    assert lines[0].get_drawstyle() == "steps-post"
    styles = {ln.get_label().split(" ")[0]: ln.get_linestyle() for ln in acrobot.get_lines()}
    assert len(set(styles.values())) == 3  # solid, dashed, dotted: all three can be seen
    band = cartpole.collections[0].get_paths()[0].vertices  # NFAC's 25-75 band
    assert band[:, 1].max() == want["q75"].max() and band[:, 1].min() == want["q25"].min()
    hatches = {c.get_hatch() for c in cartpole.collections}
    assert len(hatches) == 3  # bands that overlap stay tellable apart


def test_success_panels_have_their_own_titles():
    fig = draw_success(success_curves(frames()))
    titles = [ax.get_title() for ax in fig.axes[:2]]
    assert titles == [
        "Acrobot: runs that reached the goal so far (higher is better)",
        "Cartpole: runs that held the pole 500 steps so far (higher is better)",
    ]
    assert "lower is better" not in " ".join(titles)
    assert [t.get_text() for t in fig.axes[0].texts] == ["NFAC, CACLA and Random all at 0%"]


def test_differences_from_the_defaults_name_their_source():
    config = {
        "agent": {"name": "cacla", "gamma": 0.9, "alpha_actor": 0.01, "actor_epochs": 7},
        "env": {"name": "cartpole", "integrator": "rk4", "exploration": "gaussian"},
    }
    table = differences(config)
    assert table[["run", "setting", "default", "value", "from"]].values.tolist() == [
        ["cacla-cartpole", "agent.gamma", 0.99, 0.9, "an override"],
        ["cacla-cartpole", "env.integrator", "euler", "rk4", "an override"],
    ]  # actor_epochs is NFAC's: not compared for CACLA
    nfac = {"agent": {"name": "nfac", "critic_epochs": 1000}, "env": {"name": "cartpole"}}
    campaign = {"runs": {"nfac-cartpole": nfac}}
    row = differences(campaign).iloc[0]
    assert (row["setting"], row["from"]) == (
        "agent.critic_epochs",
        "conf/per_world/nfac-cartpole.yaml",
    )


def test_settings_from_the_tuned_file_a_run_read_are_credited_to_it(tmp_path: Path):
    path = tmp_path / "elsewhere" / "nfac-cartpole.yaml"  # wherever tuned=<file> named it
    path.parent.mkdir()
    path.write_text("actor_epochs: 300\ngamma: 0.95\n")
    record = {"path": str(path), "sha256": hashlib.sha256(path.read_bytes()).hexdigest()}
    run = {
        "agent": {"name": "nfac", "actor_epochs": 300, "critic_epochs": 1000, "gamma": 0.9},
        "env": {"name": "cartpole"},
    }

    def sources(table: pd.DataFrame) -> dict[str, str]:
        return dict(zip(table.setting, table["from"], strict=True))

    want = {
        "agent.actor_epochs": "tuned=nfac-cartpole.yaml",
        "agent.critic_epochs": "conf/per_world/nfac-cartpole.yaml",
        "agent.gamma": "an override",  # the file's 0.95 lost to the command line's 0.9
    }
    assert sources(differences(run, record)) == want  # nfac-train: the manifest's "tuned"
    campaign = {"runs": {"nfac-cartpole": run}, "tuned": {"nfac-cartpole": record}}
    assert sources(differences(campaign)) == want  # a campaign: its config's, per run
    path.write_text("actor_epochs: 400\n")  # not the file the run read: it cannot tell
    changed = sources(differences(run, record))
    assert (
        changed["agent.actor_epochs"]
        == "tuned=nfac-cartpole.yaml (changed since the run) or an override"
    )
    path.unlink()
    gone = sources(differences(run, record))
    assert (
        gone["agent.actor_epochs"] == "tuned=nfac-cartpole.yaml (not readable here) or an override"
    )
    assert gone["agent.critic_epochs"] == "conf/per_world/nfac-cartpole.yaml"


def test_report_leads_with_results_and_keeps_provenance_short(tmp_path: Path):
    root = tmp_path / "campaign"
    manifest = {
        "config": {
            "runs": {
                "cacla-cartpole": {
                    "agent": {"name": "cacla", "gamma": 0.9},
                    "env": {"name": "cartpole"},
                }
            }
        },
        "config_hash": "feedface" * 8,
        "seeds": list(range(5)),
        "git_commit": "abc",
    }
    write_campaign(root, [frames()], manifest)
    run = write_run(tmp_path / "run", run_frame("nfac", "cartpole", 9, [30, 40]), {})
    _png(run / "filmstrip.png")  # as nfac-video RUN -o RUN/filmstrip.png writes it
    out = tmp_path / "report"
    assert main([str(root), str(run), "-o", str(out), "--resamples", "50"]) == 0
    html = (out / "report.html").read_text()
    order = [
        html.index(h)
        for h in (
            "Key numbers",
            "Figure 2, recreated",
            "Statistics over runs",
            "Watch a trained policy",
            "Provenance",
        )
    ]
    assert order == sorted(order)
    assert str(tmp_path) not in html  # paths are relative to the report
    assert "../campaign/chunks/chunk-000.parquet" in html and "../campaign/manifest.json" in html
    assert "agent.gamma" in html and "an override" in html
    assert html.count("<details>") >= 3 and "The full manifest" in html
    markdown = (out / "report.md").read_text()
    links = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", markdown)
    assert any(link.startswith("filmstrips/") for link in links)
    assert all((out / link).is_file() for link in links)
    assert json.loads((root / "manifest.json").read_text())["git_commit"] == "abc"


def _png(path: Path) -> None:
    from PIL import Image

    Image.new("RGB", (40, 10), (200, 100, 50)).save(path)
