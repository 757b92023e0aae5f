"""Figures, the self-contained HTML report and its Markdown twin, and the nfac-report CLI."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import matplotlib.image
import pandas as pd
import pytest
from matplotlib.figure import Figure

from analysis.cli import default_output, main
from analysis.document import markdown_table
from analysis.figures import figure2, x_limit
from analysis.formatting import compress_ints
from analysis.load import check_frame
from analysis.spec import ENVS
from tests.helpers.synthetic import first_success_steps, run_frame, write_campaign, write_run

MANIFEST = {
    "config": {"agent": {"name": "nfac", "gamma": 0.99}},
    "config_hash": "c0ffee",
    "seeds": list(range(150)),
    "versions": {"mujoco": "3.2.7"},
    "git_commit": "abc123",
    "cpu": "Test CPU",
    "mjcf_hashes": {"acrobot.xml": "sha256:1"},
}


def campaign_frames() -> list[pd.DataFrame]:
    frames = []
    for agent, firsts in (("nfac", [10, 20, 30, 10**6]), ("cacla", [40, 50, 60, 70])):
        for seed, first in enumerate(firsts):
            steps = first_success_steps(120, first, 250 + seed, "acrobot")
            frames.append(run_frame(agent, "acrobot", seed, steps))
            frames.append(
                run_frame(agent, "cartpole", seed, first_success_steps(90, first, 500, "cartpole"))
            )
    frames.append(run_frame("random", "cartpole", 0, [20] * 90, diverged_from=80))
    return frames


@pytest.fixture(scope="module")
def campaign(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("campaign")
    write_campaign(root, campaign_frames(), MANIFEST)
    tuning = root / "tuning"
    (tuning / "plots").mkdir(parents=True)
    (tuning / "tuning_summary.json").write_text(json.dumps({"best_params": {"gamma": 0.95}}))
    fig = Figure(figsize=(2, 2))
    fig.add_subplot().plot([3, 2, 1])
    fig.savefig(tuning / "plots" / "history.png")
    return root


@pytest.fixture(scope="module")
def report(campaign: Path) -> Path:
    assert main([str(campaign), "--resamples", "100"]) == 0  # into the default campaign/report
    return campaign / "report"


def test_figures_png_and_svg(report: Path) -> None:
    for stem in ("figure2", "success_rate"):
        assert (report / f"{stem}.png").read_bytes().startswith(b"\x89PNG")
        assert "<svg" in (report / f"{stem}.svg").read_text()


def test_figures_without_a_world(tmp_path: Path) -> None:
    frame = check_frame(pd.concat(campaign_frames()[:1]))  # Acrobot only
    assert [p.name for p in figure2(frame, tmp_path)] == [
        "figure2.png",
        "figure2.svg",
    ]


def test_x_axis_follows_paper_when_data_reaches_it() -> None:
    assert x_limit(300, ENVS["acrobot"]) == 300
    assert x_limit(1000, ENVS["acrobot"]) == 1000
    assert x_limit(1500, ENVS["acrobot"]) == 1000
    assert x_limit(2500, ENVS["cartpole"]) == 2500


def test_html_is_self_contained(report: Path) -> None:
    html = (report / "report.html").read_text()
    # Figure 2, success rate, and one tuning plot, all inline.
    assert html.count('<img src="data:image/png;base64,') == 3
    assert re.findall(r'src="(?!data:)', html) == []
    assert "<link" not in html and 'href="' not in html
    for text in ("Figure 2, recreated", "Key numbers", "Statistics over runs", "Provenance"):
        assert text in html
    assert "c0ffee" in html and "0-149 (150 values)" in html  # the manifest, displayed
    assert "best_params.gamma" in html  # the tuning summary
    assert "Mann-Whitney" in html and "Holm" in html and "Wilson" in html


def test_markdown_twin_references_pngs_beside_it(report: Path) -> None:
    markdown = (report / "report.md").read_text()
    links = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", markdown)
    assert links == ["figure2.png", "success_rate.png", "tuning/history.png"]
    assert all((report / link).is_file() for link in links)
    assert (report / "figure2.svg").is_file()
    assert "| claim | curve | runs (paper: 150) | paper | ours | note |" in markdown
    # Acrobot NFAC: 3 of 4 runs at the goal by episode 30; the data stops short of episode 1000.
    assert "| NFAC | 4 | 151 | 30 |" in markdown
    assert "n/a (data ends at episode 120)" in markdown


def test_report_tables_are_written_as_csv(report: Path) -> None:
    keys = pd.read_csv(report / "data" / "key_numbers.csv")
    assert set(keys["curve"]) >= {"NFAC", "CACLA", "NFAC vs CACLA"}
    health = pd.read_csv(report / "data" / "run_health.csv")
    assert health.loc[health["agent"] == "random", "diverged"].item() == 1


def test_default_output_directory(campaign: Path, report: Path) -> None:
    assert report == campaign / "report" and (report / "report.html").is_file()
    assert default_output(str(campaign / "chunks" / "*.parquet")) == campaign / "chunks" / "report"
    assert default_output(str(campaign / "chunks" / "chunk-000.parquet")).parent.name == "chunks"


def test_output_option(campaign: Path, tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    # An unwritable output is a one-line error too (a file stands where the directory should).
    (tmp_path / "taken").write_text("")
    assert main([str(campaign), "-o", str(tmp_path / "taken" / "out")]) == 2
    assert capsys.readouterr().err.count("\n") == 1


def _bad_inputs(root: Path) -> dict[str, Path]:
    good = run_frame("nfac", "acrobot", 0, [500, 300])
    write_run(root / "missing", good.drop(columns="goal"))
    write_run(root / "corrupt", good)
    (root / "corrupt" / "results.parquet").write_bytes(b"garbage")
    (root / "empty").mkdir()
    write_run(root / "dup", pd.concat([good, good]))
    return {name: root / name for name in ("missing", "corrupt", "empty", "dup")}


@pytest.mark.parametrize(
    ("case", "expected"),
    [
        ("missing", "missing column(s) 'goal'"),
        ("corrupt", "cannot read it as Parquet"),
        ("empty", "no results found"),
        ("dup", "duplicate rows"),
    ],
)
def test_cli_bad_input_is_one_line_and_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture, case: str, expected: str
) -> None:
    path = _bad_inputs(tmp_path)[case]
    assert main([str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("nfac-report: error: ")
    assert expected in err and str(path) in err
    assert not (path / "report").exists()


def test_cli_process_exit_code_without_traceback(tmp_path: Path) -> None:
    path = _bad_inputs(tmp_path)["corrupt"]
    done = subprocess.run(
        [sys.executable, "-m", "analysis.cli", str(path)], capture_output=True, text=True
    )
    assert done.returncode == 2
    assert "Traceback" not in done.stderr and len(done.stderr.strip().splitlines()) == 1


def test_markdown_table_and_compress_ints() -> None:
    frame = pd.DataFrame({"a": [1, float("nan")], "b|c": ["x|y", "two\nlines"]})
    assert markdown_table(frame) == ("| a | b\\|c |\n|---|---|\n| 1.0 | x\\|y |\n| — | two lines |")
    assert compress_ints([0, 1, 2, 3, 7, 9, 10]) == "0-3, 7, 9-10"


def test_the_report_says_which_preset_ran_and_where_paper_and_code_disagree(tmp_path):
    from analysis.load import Manifest
    from analysis.sections import preset_section, run_presets

    class Store:  # only what the section reads
        manifests = (
            Manifest(
                tmp_path / "a",
                {"config": {"runs": {"nfac-acrobot": {"agent": {}, "preset": "original"}}}},
            ),
            Manifest(tmp_path / "b", {"config": {"agent": {}, "preset": "default"}}),
        )

    assert run_presets(Store()) == ["default", "original"]
    text = " ".join(b.text for b in preset_section(Store()).blocks)
    assert "preset=original: the authors' original code" in text
    assert "preset=default: this platform's own defaults" in text
    assert "eq. 5" in text and "actor_on_nonpositive=false" in text


def test_figure2_draws_its_curves(tmp_path):
    frames = [
        run_frame("nfac", "acrobot", seed, first_success_steps(60, first, 300, "acrobot"))
        for seed, first in enumerate((10, 20, 30, 40))
    ]
    png = next(p for p in figure2(check_frame(pd.concat(frames)), tmp_path) if p.suffix == ".png")
    image = matplotlib.image.imread(png)[..., :3]
    colored = (image.max(axis=2) - image.min(axis=2)) > 0.25  # not white, grey or black
    assert colored.sum() > 500  # the median line and the quartile band
