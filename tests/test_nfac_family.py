"""The NFAC family's later agents (docs/nfac-family.md): off-policy NFAC(lambda)-V (offnfac) and
PeNFAC (penfac). Off-policy NFAC reduces to NFAC bit for bit; a seed alone equals itself in a
population; both agree with their one-page references; they train from the command line and in a
campaign, and the analysis reads them."""

import dataclasses
import importlib
import json

import numpy as np
import pandas as pd
import pytest
import torch

from analysis import load_results
from analysis.spec import display_name
from nfac.config import compose
from nfac.engine.episodes import EpisodeStore
from nfac.engine.population import TIMES, PopulationRun
from nfac.engine.traces import (
    behaviour_density,
    lambda_returns,
    trace_coefficients,
    truncated_gaussian_density,
)
from nfac.tune.space import load_space
from tests.conftest import same_results

QUICK = ("agent.actor_epochs=100", "agent.critic_epochs=100", "agent.fitted_iterations=3")
SMALL = ("agent.actor_epochs=50", "agent.critic_epochs=50", "agent.fitted_iterations=3")
BACKENDS = ("numba", "torch")


def run(agent, world, *overrides, seed=4, population=3, episodes=6):
    cfg = compose(agent, world, f"seed={seed}", f"population={population}",
                  f"episodes={episodes}", *overrides)  # fmt: skip
    r = PopulationRun(dataclasses.replace(cfg, progress=False))
    return r, r.run()


# --- off-policy NFAC at K = 1, kappa = one, lambda = 0 is NFAC ----------------------------------


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("world", ["cartpole", "acrobot"])
def test_offnfac_with_one_episode_no_trace_and_lambda_0_is_nfac_bit_for_bit(world, backend):
    case = (*QUICK, f"agent.fit_backend={backend}")
    nfac, ours = run("nfac", world, *case)
    off, theirs = run("offnfac", world, *case, "agent.buffer_episodes=1", "agent.trace=one",
                      "agent.lam=0")  # fmt: skip
    same_results(ours, theirs, skip=("agent", *TIMES))
    assert torch.equal(nfac.agent.theta_actor, off.agent.theta_actor)
    assert torch.equal(nfac.agent.theta_critic, off.agent.theta_critic)
    assert ours.epochs.sum() > 0  # the fits really ran


def test_offnfac_reduces_to_nfac_under_the_original_preset_too():
    case = ("preset=original", *QUICK)
    _, ours = run("nfac", "cartpole", *case, episodes=4)
    _, theirs = run("offnfac", "cartpole", *case, "agent.buffer_episodes=1", "agent.trace=one",
                    "agent.lam=0", episodes=4)  # fmt: skip
    same_results(ours, theirs, skip=("agent", *TIMES))


def test_offnfac_with_a_buffer_and_traces_trains_differently_from_nfac():
    _, ours = run("nfac", "cartpole", *QUICK)
    _, theirs = run("offnfac", "cartpole", *QUICK)  # K=5, retrace, lambda 0.9
    assert not np.array_equal(ours.critic_error, theirs.critic_error)


# --- a seed alone equals itself inside a population ---------------------------------------------


@pytest.mark.parametrize(
    ("agent", "world", "overrides"),
    [
        ("offnfac", "cartpole", (*QUICK, "agent.actor_data=buffer", "agent.buffer_episodes=3")),
        ("offnfac", "acrobot", (*QUICK, "agent.trace=distance_min")),
        ("penfac", "cartpole", ("agent.batch_episodes=2",)),
        ("penfac", "acrobot", ("agent.batch_episodes=3",)),
    ],
)
@pytest.mark.parametrize("backend", BACKENDS)
def test_a_seed_alone_equals_itself_inside_a_population(agent, world, overrides, backend):
    case = (*overrides, f"agent.fit_backend={backend}")
    together_run, together = run(agent, world, *case, seed=10, population=5, episodes=6)
    alone_run, alone = run(agent, world, *case, seed=12, population=1, episodes=6)
    # bit for bit on the numba path; on the torch path the batched forward pass that acts
    # rounds with the batch's size (as for NFAC and CACLA, tests/test_population.py)
    same_results(together[together.seed == 12], alone, exact=backend == "numba")
    atol = 0 if backend == "numba" else 1e-9
    for name in ("theta_actor", "theta_critic"):
        ours, theirs = getattr(together_run.agent, name)[2], getattr(alone_run.agent, name)[0]
        torch.testing.assert_close(ours, theirs, rtol=0, atol=atol)


# --- the engine held to the one-page references -------------------------------------------------

# Measured (seed 5, 8 episodes): integer columns equal; floats at most 2e-14 relative on Acrobot,
# 1e-7 on Cartpole, whose lambda-returns over fits capped at 50 epochs carry the last bits
# further (the same cases with lam=0 agree to 1e-12). A change to the algorithm moves them by far
# more (lambda 0.9 -> 0.89, tried: 1e-3 on the first episode's critic error).
REFERENCE_CASES = {
    "offnfac-acrobot-buffer": ("offnfac", "acrobot", 1e-10,
                               (*SMALL, "agent.trace=retrace", "agent.actor_data=buffer",
                                "agent.buffer_episodes=3")),
    "offnfac-acrobot-is": ("offnfac", "acrobot", 1e-10, (*SMALL, "agent.trace=is")),
    "offnfac-cartpole-distance": ("offnfac", "cartpole", 1e-6,
                                  (*SMALL, "agent.trace=distance_min", "agent.actor_data=buffer")),
    "penfac-cartpole": ("penfac", "cartpole", 1e-8, ("agent.batch_episodes=2",)),
    "penfac-acrobot": ("penfac", "acrobot", 1e-8,
                       ("agent.batch_episodes=2", "agent.alpha_actor=0.01",
                        "agent.conserve_beta=false")),
}  # fmt: skip


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("case", list(REFERENCE_CASES))
def test_engine_equals_reference(case, backend):
    agent, world, rtol, overrides = REFERENCE_CASES[case]
    module = importlib.import_module(f"nfac.reference.{agent}")
    ref = module.train(compose(agent, world, "seed=5", "population=1", "episodes=8", *overrides))
    _, ours = run(agent, world, *overrides, f"agent.fit_backend={backend}", episodes=8)
    ours = ours[ours.seed == 5].reset_index(drop=True)
    exact = ["agent", "env", "seed", "episode", "steps", "goal", "best", "fitted_iterations",
             "epochs", "diverged"]  # fmt: skip
    for column in exact:
        np.testing.assert_array_equal(ours[column], ref[column], err_msg=column)
    for column in ("return", "critic_error"):
        np.testing.assert_allclose(ours[column], ref[column], rtol=rtol, err_msg=column)
    assert (ref.epochs > 0).any()


@pytest.mark.parametrize(("agent", "message"), [("offnfac", "rprop=fann"), ("penfac", "lecun")])
def test_what_a_reference_does_not_cover_is_refused(agent, message):
    module = importlib.import_module(f"nfac.reference.{agent}")
    switch = "agent.rprop=fann" if agent == "offnfac" else "agent.lecun=true"
    with pytest.raises(ValueError, match=message):
        module.train(compose(agent, "cartpole", "episodes=1", "population=1", switch))


# --- the pieces: lambda-returns, trace coefficients, the episode store, PeNFAC's beta -----------


def test_lambda_returns_equal_the_sum_of_traced_deltas():
    rng = np.random.default_rng(0)
    T, lam = 7, 0.8
    y, v, g, kappa = (
        rng.normal(size=T),
        rng.normal(size=T),
        rng.uniform(0.9, 1, T),
        rng.uniform(0, 2, T),
    )
    valid = np.r_[np.ones(5), np.zeros(2)]
    got = lambda_returns(y, v, g, kappa, valid, lam)
    delta = y - v
    for t in range(5):  # G_t = V(s_t) + sum_n (prod_{k=t+1..n} g_{k-1} lam kappa_k) delta_n
        total, weight = 0.0, 1.0
        for n in range(t, 5):
            if n > t:
                weight *= g[n - 1] * lam * kappa[n]
            total += weight * delta[n]
        assert got[t] == pytest.approx(v[t] + total, rel=1e-12)
    assert np.array_equal(lambda_returns(y, v, g, kappa, valid, 0.0), y)


def test_trace_coefficients_under_both_explorations():
    a, u, pi = np.array([0.5, 0.2, -0.3]), np.array([0.1, 0.2, -0.3]), np.array([0.0, 0.1, -0.3])
    mu = behaviour_density("gaussian", a, u, 0.05, 0.3)
    assert np.allclose(mu, truncated_gaussian_density(a, u, 0.3))
    grid = np.linspace(-1, 1, 20001)  # a density on [-1, 1]
    assert np.trapezoid(
        truncated_gaussian_density(grid, np.full_like(grid, 0.7), 0.3), grid
    ) == pytest.approx(1, abs=1e-6)
    same = np.array([True, True, False])
    ratio = trace_coefficients("is", "gaussian", a, u, mu, pi, same, 0.05, 0.3)
    assert np.allclose(ratio, truncated_gaussian_density(a, pi, 0.3) / mu)
    assert np.allclose(trace_coefficients("retrace", "gaussian", a, u, mu, pi, same, 0.05, 0.3),
                       np.minimum(1, ratio))  # fmt: skip
    assert np.allclose(trace_coefficients("distance", "gaussian", a, u, mu, pi, same, 0.05, 0.3),
                       1 - np.abs(a - pi) / 2)  # fmt: skip
    assert np.allclose(trace_coefficients("distance_min", "gaussian", a, u, mu, pi, same, 0, 0.3),
                       [1 - 0.1 / 2, 1 - 0.1 / 2, 1.0])  # fmt: skip
    # epsilon-greedy: exploratory (a != u) 1; greedy 1 only for the actor that chose it
    mu = behaviour_density("epsilon_greedy", a, u, 0.05, 0.3)
    assert np.allclose(mu, [0.025, 0.95, 0.95])
    got = trace_coefficients("is", "epsilon_greedy", a, u, mu, pi, same, 0.05, 0.3)
    assert np.array_equal(got, [1.0, 1.0, 0.0])


def test_the_store_keeps_the_last_k_whole_episodes_oldest_first():
    store = EpisodeStore(2, 3, 4, 1)
    for episode in range(5):  # agent 0 only; episode e has e + 1 transitions, r = e
        for _ in range(episode % 4 + 1):
            one = np.ones(1)
            store.add(
                np.array([0]),
                one[:, None],
                one * 0,
                one * 0,
                one * episode,
                one,
                one[:, None],
                one * 0,
                one,
            )
        if episode < 4:
            store.keep(np.array([0]))
    batch = store.batch(np.array([0, 1]))
    r = batch["r"][0, :, 0].numpy()[batch["valid"][0, :, 0].numpy() > 0]
    assert r.tolist() == [2, 2, 2, 3, 3, 3, 3, 4]  # episodes 2, 3 and the newest, 4
    assert batch["newest"][0, :, 0].numpy().tolist() == [False] * 7 + [True]
    assert batch.lengths.tolist() == [8, 0]
    laid = batch.layout(batch["r"])
    assert laid.shape == (2, 3, 4) and laid[0, 1].tolist() == [3, 3, 3, 3]
    torch.testing.assert_close(batch.flat(laid) * batch["valid"], batch["r"] * batch["valid"])


def test_penfac_updates_every_batch_and_keeps_beta_in_its_range():
    r, df = run("penfac", "cartpole", "agent.batch_episodes=3", population=2, episodes=9)
    fits = df[df.seed == 4].fitted_iterations.tolist()
    assert fits == [0, 0, 10] * 3  # an update after every third episode
    beta = r.agent.beta
    assert ((beta >= 0.01) & (beta <= 20)).all() and not np.allclose(beta, 1e-4)
    assert (r.agent.actor_adam.steps == 3 * 30).all() and (r.agent.critic_adam.steps == 30).all()


# --- the platform: command line, campaign, analysis, search spaces ------------------------------


def test_nfac_train_runs_offnfac(tmp_path, cli):
    out = tmp_path / "run"
    proc = cli("nfac-train", "agent=offnfac", "env=cartpole", "episodes=5", "population=2",
               *QUICK, f"hydra.run.dir={out}", cwd=tmp_path)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    df = pd.read_parquet(out / "results.parquet")
    assert (df.agent == "offnfac").all() and len(df) == 10
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["config"]["agent"]["trace"] == "retrace"


def test_a_bad_trace_is_a_one_line_error(tmp_path, cli):
    proc = cli("nfac-train", "agent=offnfac", "agent.trace=vtrace", cwd=tmp_path, timeout=120)
    assert proc.returncode == 2
    assert proc.stderr.strip().count("\n") == 0 and "agent.trace='vtrace'" in proc.stderr


def test_tiny_campaign_of_both_agents_and_its_analysis(tmp_path, cli):
    out = tmp_path / "c"
    caps = [f"+campaign.overrides.offnfac.agent.{k}" for k in
            ("actor_epochs=100", "critic_epochs=100", "fitted_iterations=3")]  # fmt: skip
    proc = cli("nfac-campaign", "campaign.agents=[offnfac,penfac]", "campaign.worlds=[cartpole]",
               "campaign.episodes.cartpole=4", "campaign.seeds=2", "campaign.chunk_size=2",
               "~campaign.overrides", *caps, "progress=false", "backend=sequential",
               f"out={out}", cwd=tmp_path)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    frame = load_results([out])
    assert sorted(frame.agent.unique()) == ["offnfac", "penfac"] and len(frame) == 2 * 2 * 4
    assert display_name("offnfac") == "Off-policy NFAC" and display_name("penfac") == "PeNFAC"


@pytest.mark.parametrize("name", ["offnfac-acrobot", "offnfac-cartpole", "penfac-acrobot",
                                  "penfac-cartpole"])  # fmt: skip
def test_search_spaces_load(name):
    assert load_space(name).params
