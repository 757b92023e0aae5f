"""PeNFAC (Zimmer & Weng 2019) for one seed, in one page.

A readable specification of what nfac/engine/agents/penfac.py computes for one agent, and the
oracle tests/test_nfac_family.py holds the engine to. Every ``batch_episodes`` episodes, on them
(collected by one actor), then forgotten:

  critic  ``fitted_iterations`` times: lambda-returns G with the current critic, backward in
          each episode (G_t = y_t + g_t lambda (G_{t+1} - V(s_{t+1})), y_t = r + g_t V(s')
          (1 - absorbing)), then ``critic_steps`` Adam steps on 1/2 mean (V(s) - G)^2;
  actor   A = GAE(lambda) with the fitted critic (G - V); if some A > 0, ``actor_steps`` Adam
          steps on sum_{A>0} A 1/2 (a - pi(s))^2 + beta sum 1/2 (u - pi(s))^2, u the greedy
          actions the episodes were collected with; before each step but the first, beta halves
          if the RMS distance |u - pi(s)| < target/1.5, doubles if > 1.5 target, then is clipped
          to [0.01, 20].

Both optimisers are torch's Adam, kept for the whole run. The networks are NFAC's
(nfac/reference/nfac.py). Covered: every PeNFAC setting; not ``lecun``, ``clip_derivative``,
``standard_score``, ``time_input`` (a ``ValueError`` names them).
"""

from __future__ import annotations

import math
import time

import gymnasium as gym
import numpy as np
import pandas as pd
import torch

from envs import MAX_STEPS
from envs.registration import IDS
from nfac.config import TrainConfig
from nfac.reference.acting import explore, hold
from nfac.reference.acting import measure as episode_measure
from nfac.reference.nfac import INIT_SCALE, init_net, net

FIXED = {"clip_derivative": False, "lecun": False, "standard_score": False, "time_input": False}


def returns(ep: dict, critic, lam: float):
    """(G, V(s)) of one episode with plain lambda."""
    v = net(critic, ep["S"], False)
    g = (ep["R"] + ep["D"] * net(critic, ep["S2"], False) * (1 - ep["ABSORBING"])).clone()
    for t in range(len(g) - 2, -1, -1):
        g[t] = g[t] + ep["D"][t] * lam * (g[t + 1] - v[t + 1])
    return g, v


def train(cfg: TrainConfig) -> pd.DataFrame:
    """Train PeNFAC for the seed ``cfg.seed``; one row per episode, with the columns of
    nfac/engine/population.py."""
    a = cfg.agent
    if a.name != "penfac" or cfg.population != 1:
        raise ValueError("the PeNFAC reference trains one seed of agent=penfac: population=1")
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
    adam = dict(betas=(a.adam_beta1, a.adam_beta2), eps=a.adam_epsilon)
    actor_opt = torch.optim.Adam(actor, lr=a.alpha_actor, **adam)
    critic_opt = torch.optim.Adam(critic, lr=a.alpha_critic, **adam)
    beta, batch = a.beta_start, []

    rows, best = [], -1 if cfg.env.name == "cartpole" else MAX_STEPS
    for episode in range(1, cfg.episodes + 1):
        s, _ = env.reset()
        steps, ret, over, transitions = 0, 0.0, False, []
        while not over:
            with torch.no_grad():
                u = net(actor, torch.from_numpy(s), True).item()
            act, _ = explore(u, cfg.env.exploration, a, explore_rng)
            s2, r, discount, k, raw, terminated, truncated = hold(env, act, a)
            steps, ret, over = steps + k, ret + raw, terminated or truncated
            transitions.append((s, [u], [act], [r], [discount], s2, [float(terminated)]))
            s = s2
        measure, goal = episode_measure(cfg.env.name, steps, terminated, truncated)
        best = min(best, measure) if cfg.env.name == "acrobot" else max(best, measure)
        names = ("S", "U", "A", "R", "D", "S2", "ABSORBING")
        columns = zip(*transitions, strict=True)
        batch.append({n: torch.tensor(np.array(c)) for n, c in zip(names, columns, strict=True)})
        error, iterations, epochs = math.nan, 0, 0

        if len(batch) == a.batch_episodes:
            S, A, U = (torch.cat([e[n] for e in batch]) for n in ("S", "A", "U"))
            # --- the critic first: fitted iterations, Adam steps toward lambda-returns --------
            for _ in range(a.fitted_iterations):
                with torch.no_grad():
                    g, v = map(
                        torch.cat, zip(*(returns(e, critic, a.lam) for e in batch), strict=True)
                    )
                    error = (v - g).pow(2).mean().item()
                for _ in range(a.critic_steps):
                    critic_opt.zero_grad()
                    (0.5 * (net(critic, S, False) - g).pow(2).mean()).backward()
                    critic_opt.step()
            iterations, epochs = a.fitted_iterations, a.fitted_iterations * a.critic_steps

            # --- the actor: GAE(lambda), the penalised sign-of-advantage loss -----------------
            with torch.no_grad():
                g, v = map(torch.cat, zip(*(returns(e, critic, a.lam) for e in batch), strict=True))
                advantage = g - v
            weight = torch.where(advantage > 0, advantage, torch.zeros_like(advantage))
            if (advantage > 0).any():
                b = beta if a.conserve_beta else a.beta_start
                for step in range(a.actor_steps):
                    pi = net(actor, S, True)
                    if step > 0 and a.trust_region:
                        d = (U - pi.detach()).pow(2).mean().sqrt().item()
                        b = (
                            b / 2
                            if d < a.beta_target / 1.5
                            else b * 2
                            if d > a.beta_target * 1.5
                            else b
                        )
                        b = min(max(b, 0.01), 20.0)
                    penalty = b if a.trust_region else 0.0
                    loss = (weight * 0.5 * (A - pi).pow(2)).sum() + penalty * 0.5 * (U - pi).pow(
                        2
                    ).sum()
                    actor_opt.zero_grad()
                    loss.backward()
                    actor_opt.step()
                beta, epochs = b, epochs + a.actor_steps
            batch = []

        diverged = not all(p.isfinite().all() for p in actor + critic) or (
            iterations > 0 and not math.isfinite(error)
        )
        rows.append(
            {"agent": "penfac", "env": cfg.env.name, "seed": cfg.seed, "episode": episode,
             "steps": measure, "measure": float(measure), "return": ret, "goal": goal,
             "best": best, "critic_error": error,
             "fitted_iterations": iterations, "epochs": epochs,
             "wall_time": time.perf_counter() - started,
             "cpu_time": time.process_time() - cpu_started, "diverged": diverged}
        )  # fmt: skip
        if diverged:
            break
    env.close()
    return pd.DataFrame(rows)
