"""Off-policy NFAC(lambda)-V for one seed, in one page (NFAC's page, nfac/reference/nfac.py, first).

A readable specification of what nfac/engine/agents/offnfac.py computes for one agent, and the
oracle tests/test_nfac_family.py holds the engine to. NFAC, with the last K whole episodes kept,
each transition with mu(a|s), the density of the exploration that chose a around the greedy u:

  kappa_t  one: 1 | is: pi/mu | retrace: min(1, pi/mu) | distance: 1 - |a - pi(s)|/2 |
           distance_min: 1 - min(|a - pi(s)|, |u - pi(s)|)/2, pi the same exploration around the
           current actor (epsilon-greedy: a mixture with an atom at the greedy action);
  G_t      = y_t + g_t lambda kappa_{t+1} (G_{t+1} - V(s_{t+1})) backward in each episode, y_t the
           one-step target r + g_t V(s_{t+1}) (1 - absorbing), g_t the bootstrap discount;
  actor    NFAC's fit, its sign from G_t - V(s_t) (critic before the update): on the last episode
           with kappa = 1 (``actor_data=last``), or on all K with kappa (w.r.t. the actor before
           the fit) in the traces and each advantage times its own kappa (``buffer``);
  critic   NFAC's fitted iterations, on every stored episode, toward G with V_k and kappa
           w.r.t. the actor after its fit.

Covers what the NFAC reference covers (``FIXED`` there), and every OffNFAC setting.
"""

from __future__ import annotations

import math
import time
from collections import deque

import gymnasium as gym
import numpy as np
import pandas as pd
import torch

from envs import MAX_STEPS
from envs.registration import IDS
from nfac.config import TrainConfig
from nfac.reference.acting import explore, hold
from nfac.reference.acting import measure as episode_measure
from nfac.reference.nfac import FIXED, INIT_SCALE, RESTART_SCALE, fit, init_net, net, rprop


def truncated_gaussian(a: float, mean: float, sigma: float) -> float:
    """The density at a of N(mean, sigma) truncated to [-1, 1]."""
    cdf = lambda x: 0.5 * (1 + math.erf((x - mean) / (sigma * math.sqrt(2))))  # noqa: E731
    peak = math.exp(-0.5 * ((a - mean) / sigma) ** 2) / (sigma * math.sqrt(2 * math.pi))
    return peak / (cdf(1.0) - cdf(-1.0))


def density(cfg, a: float, explored: bool, centre: float, same: bool) -> float:
    """The exploration's density at a around ``centre``: a truncated Gaussian, or epsilon-greedy's
    mixture, whose atom (1 - eps) sits at a greedy a only if the actor that chose it (``same``)
    gives ``centre``: a changed actor's output differs from it almost surely."""
    agent = cfg.agent
    if cfg.env.exploration == "gaussian":
        return truncated_gaussian(a, centre, agent.sigma)
    if explored:
        return agent.epsilon / 2
    return (1 - agent.epsilon) * same


def kappas(cfg, ep: dict, pi: torch.Tensor, same: bool) -> torch.Tensor:
    """Each transition's trace coefficient, pi the current actor's outputs on the episode,
    ``same``: whether the current actor is the one that collected it."""
    out = []
    actions, greedy, outputs = ep["A"][:, 0].tolist(), ep["U"][:, 0].tolist(), pi[:, 0].tolist()
    for a, u, mu, explored, p in zip(
        actions, greedy, ep["MU"], ep["EXPLORED"], outputs, strict=True
    ):
        trace = cfg.agent.trace
        if trace == "one":
            out.append(1.0)
        elif trace == "distance":
            out.append(1 - abs(a - p) / 2)
        elif trace == "distance_min":
            out.append(1 - min(abs(a - p), abs(u - p)) / 2)
        else:
            ratio = density(cfg, a, explored, p, same) / mu
            out.append(ratio if trace == "is" else min(1.0, ratio))
    return torch.tensor(out)[:, None]


def lambda_return(ep: dict, critic, kappa: torch.Tensor, lam: float):
    """(G, V(s)) of one episode with the critic ``critic``."""
    v = net(critic, ep["S"], False)
    g = ep["R"] + ep["D"] * net(critic, ep["S2"], False) * (1 - ep["ABSORBING"])
    if lam == 0:
        return g, v
    g = g.clone()
    for t in range(len(g) - 2, -1, -1):
        g[t] = g[t] + ep["D"][t] * lam * kappa[t + 1] * (g[t + 1] - v[t + 1])
    return g, v


def train(cfg: TrainConfig) -> pd.DataFrame:
    """Train off-policy NFAC for the seed ``cfg.seed``; one row per episode, with the columns of
    nfac/engine/population.py."""
    a = cfg.agent
    if a.name != "offnfac" or cfg.population != 1:
        raise ValueError("the OffNFAC reference trains one seed of agent=offnfac: population=1")
    for switch, value in FIXED.items():
        if getattr(a, switch) != value:
            raise ValueError(f"{switch}={getattr(a, switch)} not covered by the reference")
    started, cpu_started = time.perf_counter(), time.process_time()
    world_rng, explore_rng, init_rng = map(
        np.random.default_rng, np.random.SeedSequence(cfg.seed).spawn(3)
    )
    env = gym.make(IDS[cfg.env.name], integrator=cfg.env.integrator)
    env.np_random = world_rng
    actor = init_net(init_rng, 4, a.actor_hidden, INIT_SCALE)
    critic = init_net(init_rng, 4, a.critic_hidden, INIT_SCALE)
    actor_opt = rprop(actor)
    store = deque(maxlen=a.buffer_episodes)  # the last K whole episodes

    rows, best = [], -1 if cfg.env.name == "cartpole" else MAX_STEPS
    for episode in range(1, cfg.episodes + 1):
        # --- act for one episode, keeping u, a and mu(a|s) of every decision ------------------
        s, _ = env.reset()
        steps, ret, over, transitions = 0, 0.0, False, []
        while not over:
            with torch.no_grad():
                u = net(actor, torch.from_numpy(s), True).item()
            act, explored = explore(u, cfg.env.exploration, a, explore_rng)
            mu = density(cfg, act, explored, u, True)
            s2, r, discount, k, raw, terminated, truncated = hold(env, act, a)
            steps, ret, over = steps + k, ret + raw, terminated or truncated
            transitions.append(
                (s, [u], [act], [r], [discount], s2, [float(terminated)], mu, explored)
            )
            s = s2
        measure, goal = episode_measure(cfg.env.name, steps, terminated, truncated)
        best = min(best, measure) if cfg.env.name == "acrobot" else max(best, measure)
        columns = list(zip(*transitions, strict=True))
        names = ("S", "U", "A", "R", "D", "S2", "ABSORBING")
        ep = {name: torch.tensor(np.array(col)) for name, col in zip(names, columns, strict=False)}
        ep["MU"], ep["EXPLORED"] = list(columns[7]), list(columns[8])
        store.append(ep)

        # --- the actor: NFAC's fit, the sign of a lambda-advantage deciding each target -------
        buffer = a.actor_data == "buffer"
        data = list(store) if buffer else [ep]
        xs, targets, toward = [], [], []
        with torch.no_grad():
            for e in data:
                pi = net(actor, e["S"], True)
                kappa = kappas(cfg, e, pi, e is ep) if buffer else torch.ones_like(e["R"])
                g, v = lambda_return(e, critic, kappa, a.lam)
                improved = ((g - v) * (kappa if buffer else 1) > 0)[:, 0]
                use = improved | a.actor_on_nonpositive
                # toward a where it did better; an older episode's greedy a is an older actor's
                toward_a = improved & (torch.tensor(e["EXPLORED"]) | (e is not ep))
                xs.append(e["S"][use])
                targets.append(e["A"][use])
                toward.append(toward_a[use, None])
            x = torch.cat(xs)  # elsewhere pi(s), computed on x as the fit's first epoch does
            y = torch.where(torch.cat(toward), torch.cat(targets), net(actor, x, True))
        if not a.persist_actor_rprop:
            actor_opt = rprop(actor)
        acted = [p.detach().clone() for p in actor]
        epochs, _, diverged = fit(actor, actor_opt, x, y, True, a.actor_tolerance, a.actor_epochs)
        # the actor is still the one that collected ``ep`` (a fit may leave it as it was)
        unchanged = all(torch.equal(p, q) for p, q in zip(actor, acted, strict=True))
        epochs = 0 if diverged else epochs

        # --- the critic: fitted iterations toward lambda-returns over every stored episode ----
        S = torch.cat([e["S"] for e in store])
        with torch.no_grad():
            pis = [net(actor, e["S"], True) for e in store]
        iteration, error, calm = 0, math.nan, 0
        while not diverged:
            with torch.no_grad():
                target = torch.cat([
                    lambda_return(e, critic, kappas(cfg, e, pi, unchanged and e is ep), a.lam)[0]
                    for e, pi in zip(store, pis, strict=True)
                ])  # fmt: skip
            if a.critic_from_scratch:
                critic = init_net(init_rng, 4, a.critic_hidden, RESTART_SCALE)
            iteration += 1
            n, mse, diverged = fit(
                critic, rprop(critic), S, target, False, a.critic_tolerance, a.critic_epochs
            )
            if diverged:
                break
            epochs += n
            calm = calm + 1 if abs(mse - error) < a.iteration_tolerance else 0
            error = mse
            if calm >= 2 or iteration >= a.fitted_iterations:
                break

        rows.append(
            {"agent": "offnfac", "env": cfg.env.name, "seed": cfg.seed, "episode": episode,
             "steps": measure, "measure": float(measure), "return": ret, "goal": goal,
             "best": best, "critic_error": error,
             "fitted_iterations": iteration, "epochs": epochs,
             "wall_time": time.perf_counter() - started,
             "cpu_time": time.process_time() - cpu_started, "diverged": diverged}
        )  # fmt: skip
        if diverged:
            break
    env.close()
    return pd.DataFrame(rows)
