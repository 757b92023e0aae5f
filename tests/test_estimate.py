"""``estimate=true`` before a campaign or a study: a projection from a measured sample (or from
the study's own finished trials), printed, and nothing written."""

import optuna
from optuna.trial import TrialState

from nfac.tune.estimate import study_cost

TINY_CAMPAIGN = [
    "campaign.agents=[nfac,cacla]",
    "campaign.worlds=[cartpole]",
    "campaign.episodes.cartpole=20",
    "campaign.seeds=4",
    "campaign.chunk_size=2",
    "~campaign.overrides",
    "+campaign.overrides.nfac.agent.actor_epochs=50",
    "+campaign.overrides.nfac.agent.critic_epochs=50",
    "estimate_budget=2",
]
TINY_STUDY = [
    "agent=cacla",
    "env=cartpole",
    "population=2",
    "episodes=20",
    "trials=6",
    "reevaluate.top=1",
    "reevaluate.population=4",
    "reevaluate.seed=100",
    "progress=false",
    "estimate_budget=2",
]


def files(root) -> list[str]:
    return sorted(str(p.relative_to(root)) for p in root.rglob("*"))


def test_a_campaign_estimate_samples_every_run_and_writes_nothing(tmp_path, cli):
    proc = cli("nfac-campaign", *TINY_CAMPAIGN, "out=c", "estimate=true", cwd=tmp_path, timeout=600)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[0].startswith("nfac-campaign: campaign ") and "2 runs x 4 seeds" in lines[0]
    assert any(ln.strip().startswith("projected ") and "on 2 worker(s)" in ln for ln in lines)
    for run_name in ("nfac-cartpole", "cacla-cartpole"):
        assert any(ln.strip().startswith(f"{run_name}: episodes 1-") for ln in lines), lines
    assert files(tmp_path) == []  # no campaign directory, no Hydra record


def test_a_new_studys_estimate_samples_its_baseline_and_writes_nothing(tmp_path, cli):
    proc = cli("nfac-tune", *TINY_STUDY, "out=t", "estimate=true", cwd=tmp_path, timeout=600)
    assert proc.returncode == 0, proc.stderr
    out = proc.stdout
    assert "a new study: no trial has run" in out and "sampled: baseline: episodes 1-" in out
    assert "to run: 6 trial(s)" in out and "re-evaluation: 2 trial(s) on 4 fresh seeds" in out
    assert files(tmp_path) == []  # the SQLite file is not created


def test_a_studys_estimate_uses_its_finished_trials(tmp_path, cli):
    run_proc = cli("nfac-tune", *TINY_STUDY, "out=t", "trials=4", cwd=tmp_path, timeout=600)
    assert run_proc.returncode == 0, run_proc.stderr
    before = {p: p.stat().st_mtime_ns for p in tmp_path.rglob("*") if p.is_file()}
    proc = cli("nfac-tune", *TINY_STUDY, "out=t", "estimate=true", cwd=tmp_path, timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert "done: 4 of 6 trials: " in proc.stdout
    assert "to run: 2 trial(s)" in proc.stdout and "finished trials" in proc.stdout
    assert "sampled:" not in proc.stdout  # 4 complete trials stand for a trial
    after = {p: p.stat().st_mtime_ns for p in tmp_path.rglob("*") if p.is_file()}
    assert after == before


def test_a_bad_estimate_budget_is_a_one_line_error(tmp_path, cli):
    proc = cli(
        "nfac-tune",
        *TINY_STUDY,
        "out=t",
        "estimate=true",
        "estimate_budget=-1",
        cwd=tmp_path,
        timeout=600,
    )
    assert proc.returncode != 0 and len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    assert "estimate_budget" in proc.stderr and files(tmp_path) == []


def test_study_cost_counts_finished_trials_and_their_recorded_seconds():
    def trial(state, seconds=None):
        attrs = {} if seconds is None else {"seconds": seconds}
        value = 1.0 if state == TrialState.COMPLETE else None
        return optuna.trial.create_trial(state=state, value=value, user_attrs=attrs)

    trials = [
        trial(TrialState.COMPLETE, 60.0),
        trial(TrialState.COMPLETE, 120.0),
        trial(TrialState.PRUNED, 30.0),
        trial(TrialState.FAIL),
    ]
    cost = study_cost(trials, budget=10)
    assert cost.finished == 3 and cost.failed == 1
    assert cost.per_trial() == 70.0  # pruned trials count: they are the study's pruning rate
    assert study_cost(trials[:2], budget=10).per_trial() is None  # too few to stand for a trial
    assert cost.summary().startswith("4 of 10 trials: 2 complete (median 1.5 min), 1 pruned")
