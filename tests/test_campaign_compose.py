"""Campaigns that compose: a -m sweep gives each point its own directory, a refusal names the
user's key, and a campaign grows by more seeds without fresh=true, old chunks untouched."""

import json

import pandas as pd
import pytest

from nfac.campaign import Campaign, CampaignError, run_campaign
from nfac.campaign.directory import explain, growth
from tests.conftest import same_results, train_config

TINY = [
    "campaign=quick",
    "preset=default",  # the dataclass defaults the reference configs hold
    "campaign.agents=[random]",
    "campaign.worlds=[cartpole]",
    "campaign.episodes.cartpole=4",
    "campaign.chunk_size=2",
    "backend=sequential",
    "progress=false",
]


def campaign(seeds: int, agent: str = "cacla", episodes: int = 3) -> Campaign:
    cfg = train_config(agent, population=seeds, episodes=episodes)
    return Campaign.of("grow", [cfg], chunk_size=2)


def chunk_bytes(out) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted((out / "chunks").glob("*.parquet"))}


def rows(out) -> pd.DataFrame:
    return pd.read_parquet(out / "chunks")


def test_multirun_gives_each_point_its_own_directory(tmp_path, cli):
    proc = cli("nfac-campaign", "-m", *TINY, "campaign.seeds=1,2", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    points = sorted(p for p in (tmp_path / "multirun").glob("campaign/quick/*/*") if p.is_dir())
    assert [p.name.split("-")[0] for p in points] == ["0", "1"]
    assert "campaign.seeds=1" in points[0].name and "campaign.seeds=2" in points[1].name
    for point, seeds in zip(points, ([0], [0, 1]), strict=True):
        assert json.loads((point / "manifest.json").read_text())["seeds"] == seeds
        assert sorted(pd.read_parquet(point / "chunks").seed.unique()) == seeds
        assert (point / "nfac-campaign.log").is_file() and (point / ".hydra").is_dir()
    assert not (tmp_path / "runs").exists()


def test_a_campaign_grows_by_more_seeds_and_keeps_its_old_chunks(tmp_path):
    out = tmp_path / "c"
    assert run_campaign(campaign(3), out, backend_name="sequential", progress=False) == []
    before = chunk_bytes(out)
    assert list(before) == ["cacla-cartpole-000-001.parquet", "cacla-cartpole-002-002.parquet"]
    assert run_campaign(campaign(6), out, backend_name="sequential", progress=False) == []
    after = chunk_bytes(out)
    # the partial chunk 002-002 stays as it was; the new seeds get chunks of their own
    assert list(after) == [
        *before,
        "cacla-cartpole-003-004.parquet",
        "cacla-cartpole-005-005.parquet",
    ]
    assert all(after[name] == data for name, data in before.items())
    record = json.loads((out / "manifest.json").read_text())
    assert record["seeds"] == [0, 1, 2, 3, 4, 5] and record["seed_segments"] == [3]
    assert [(g["from_seeds"], g["to_seeds"]) for g in record["growth"]] == [(3, 6)]
    # a rerun of the grown campaign is a no-op with the same layout
    assert run_campaign(campaign(6), out, backend_name="sequential", progress=False) == []
    assert chunk_bytes(out) == after
    # the grown campaign's results are those of a campaign that had 6 seeds from the start
    fresh = tmp_path / "fresh"
    assert run_campaign(campaign(6), fresh, backend_name="sequential", progress=False) == []
    same_results(rows(out), rows(fresh), key=["seed", "episode"])


def test_shrinking_or_other_changes_are_refused_in_the_users_terms(tmp_path):
    out = tmp_path / "c"
    assert run_campaign(campaign(4), out, backend_name="sequential", progress=False) == []
    with pytest.raises(CampaignError, match=r"campaign.seeds changed from 4 to 2"):
        run_campaign(campaign(2), out, backend_name="sequential", progress=False)
    with pytest.raises(CampaignError, match=r"campaign.episodes.cartpole changed from 3 to 4"):
        run_campaign(campaign(6, episodes=4), out, backend_name="sequential", progress=False)


def test_the_cli_grows_a_campaign_and_names_campaign_seeds(tmp_path, cli):
    out = f"out={tmp_path / 'c'}"
    assert cli("nfac-campaign", *TINY, "campaign.seeds=2", out, cwd=tmp_path).returncode == 0
    grown = cli("nfac-campaign", *TINY, "campaign.seeds=3", out, cwd=tmp_path)
    assert grown.returncode == 0, grown.stderr
    assert "grows from 2 to 3 seeds" in grown.stdout
    shrunk = cli("nfac-campaign", *TINY, "campaign.seeds=1", out, cwd=tmp_path)
    lines = shrunk.stderr.strip().splitlines()
    assert shrunk.returncode == 2 and len(lines) == 1
    assert "campaign.seeds changed from 3 to 1" in lines[0] and "runs." not in lines[0]


def test_growth_is_only_more_seeds():
    old = campaign(4).config()
    assert growth(old, campaign(6).config()) == 4
    assert growth(old, campaign(4).config()) is None
    assert growth(old, campaign(2).config()) is None
    assert growth(old, campaign(6, episodes=5).config()) is None
    assert explain(old, campaign(6, agent="random").config()).startswith(
        "campaign.agents or campaign.worlds changed"
    )
