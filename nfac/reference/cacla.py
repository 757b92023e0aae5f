"""CACLA (Van Hasselt & Wiering 2007) for one seed, in one page.

A readable specification of what the population engine (nfac/engine/population.py,
nfac/engine/agents/cacla.py) computes for one agent, and the oracle tests/test_reference.py holds
the engine to. Online: at
every decision, with the critic before its update,

  delta = r + gamma V(s') (1 - absorbing) - V(s);
  critic: one SGD step on (V(s) - target)^2 / 2, rate alpha_critic;
  actor:  if delta > 0, one SGD step on (pi(s) - a)^2 / 2 toward the executed action a, rate
          alpha_actor; CACLA+Var (``variance``) takes ceil(delta / sqrt(var)) such steps, with
          the running variance var <- (1 - beta) var + beta delta^2 (initially 1).

Covered: every switch CACLA reads, so both presets: ``discount``, ``variance``,
``alpha_per_connection``, ``lecun``, ``clip_derivative``, ``standard_score``, ``time_input``.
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

# the original code's constants (docs/fidelity.md), as the engine uses them
INIT_SCALE = 0.1  # initial weights uniform in [-0.1, 0.1]
LECUN_GAIN, LECUN_SLOPE = math.sqrt(3.0), math.atanh(1.0 / math.sqrt(3.0))  # f(1) = 1
CLIP = 0.98  # clip_derivative: a tanh unit's derivative taken at its value clipped to +-0.98
MIN_STD = 1e-3  # standard_score: the smallest spread an input is divided by


# --- a one-hidden-layer perceptron as four explicit tensors (as in nfac/reference/nfac.py) ------
def init_net(rng, inputs: int, hidden: int, lecun: bool) -> list:
    """[W1 (inputs x hidden), b1, W2 (hidden x 1), b2], drawn as one flat vector in the engine's
    order (nfac/engine/nets.py) so that the same random numbers become the same weights: uniform in
    [-0.1, 0.1], or (``lecun``) N(0, sqrt(c) / 2), c a unit's inputs with its bias."""
    first, size = (inputs + 1) * hidden, (inputs + 1) * hidden + hidden + 1
    if lecun:
        std = np.where(np.arange(size) < first, math.sqrt(inputs + 1), math.sqrt(hidden + 1)) / 2
        flat = std * rng.standard_normal(size)
    else:
        flat = rng.uniform(-INIT_SCALE, INIT_SCALE, size)
    shapes = [(inputs, hidden), (hidden,), (hidden, 1), (1,)]
    parts = zip(torch.from_numpy(flat).split([math.prod(s) for s in shapes]), shapes, strict=True)
    return [p.reshape(shape).clone().requires_grad_() for p, shape in parts]


def with_slope(value: torch.Tensor, z: torch.Tensor, slope: torch.Tensor) -> torch.Tensor:
    """``value`` (a function of ``z``) whose derivative is replaced by ``slope`` (FANN's clip)."""
    return value.detach() + slope.detach() * (z - z.detach())


def net(params: list, x: torch.Tensor, squash: bool, cfg) -> torch.Tensor:
    """Hidden units tanh(z / 2), or LeCun's sqrt 3 tanh(0.6585 z); a tanh output (the actor) or a
    linear one (the critic). A hidden unit A tanh(k z / 2) is computed as the engine computes it,
    A (2 sigmoid(k z) - 1), so that both round alike. With ``clip_derivative``, tanh derivatives
    are taken at values clipped to +-0.98 (FANN's rule, which keeps saturated units learning)."""
    w1, b1, w2, b2 = params
    gain, k = (LECUN_GAIN, 2 * LECUN_SLOPE) if cfg.lecun else (1.0, 1.0)
    z = k * (x @ w1 + b1)
    s = torch.sigmoid(z)
    if cfg.clip_derivative:
        clipped = s.clamp((1 - CLIP) / 2, (1 + CLIP) / 2)
        s = with_slope(s, z, clipped * (1 - clipped))
    y = gain * (2 * s - 1) @ w2 + b2
    if not squash:
        return y
    t = torch.tanh(y)
    return with_slope(t, y, 1 - t.clamp(-CLIP, CLIP) ** 2) if cfg.clip_derivative else t


def sgd_step(params: list, loss: torch.Tensor, rate: float) -> None:
    """p <- p - rate d loss / dp for every tensor p of a network."""
    for p in params:
        p.grad = None
    loss.backward()
    with torch.no_grad():
        for p in params:
            p -= rate * p.grad


def train(cfg: TrainConfig) -> pd.DataFrame:
    """Train CACLA for the seed ``cfg.seed`` for ``cfg.episodes`` episodes; one row per
    episode, with the columns of nfac/engine/population.py."""
    a = cfg.agent
    if a.name != "cacla" or cfg.population != 1:
        raise ValueError("the CACLA reference trains one seed of agent=cacla: population=1")
    started, cpu_started = time.perf_counter(), time.process_time()

    # --- random streams: SeedSequence(seed) spawns the world's, exploration's and init's -------
    world_rng, explore_rng, init_rng = map(
        np.random.default_rng, np.random.SeedSequence(cfg.seed).spawn(3)
    )
    env = gym.make(IDS[cfg.env.name], integrator=cfg.env.integrator)
    env.np_random = world_rng  # the world's random start (the cartpole's push)

    # --- inputs: the observation, optionally z-scored online (Welford) and the time elapsed ----
    count, mean, m2 = 0, np.zeros(4), np.zeros(4)

    def see(obs: np.ndarray, steps: int) -> torch.Tensor:
        nonlocal count, mean, m2
        x = obs
        if a.standard_score:
            count += 1
            delta = obs - mean
            mean = mean + delta / count
            m2 = m2 + delta * (obs - mean)
            x = (obs - mean) / np.maximum(np.sqrt(m2 / count), MIN_STD)
        return torch.from_numpy(np.append(x, steps / MAX_STEPS) if a.time_input else x)

    # --- networks: the actor first, then the critic, from the init stream; their rates --------
    dim = 4 + a.time_input
    actor = init_net(init_rng, dim, a.actor_hidden, a.lecun)
    critic = init_net(init_rng, dim, a.critic_hidden, a.lecun)
    alpha_actor, alpha_critic = a.alpha_actor, a.alpha_critic
    if a.alpha_per_connection:  # the original: per weight, and FANN halves a tanh output's error
        alpha_actor /= 2 * sum(p.numel() for p in actor)
        alpha_critic /= sum(p.numel() for p in critic)
    variance = 1.0

    rows, best, diverged = [], -1 if cfg.env.name == "cartpole" else MAX_STEPS, False
    for episode in range(1, cfg.episodes + 1):
        obs, _ = env.reset()
        s, steps, ret, over, sq_delta, decisions = see(obs, 0), 0, 0.0, False, 0.0, 0
        while not over:
            # --- act: the action held for decision_each physics steps --------------------------
            with torch.no_grad():
                u = net(actor, s, True, a).item()
            act, _ = explore(u, cfg.env.exploration, a, explore_rng)
            obs, r, discount, k, raw, terminated, truncated = hold(env, act, a)
            steps, ret, over = steps + k, ret + raw, terminated or truncated
            s2 = see(obs, steps)

            # --- the critic: one semi-gradient step, the target held fixed ---------------------
            with torch.no_grad():
                target = r + discount * net(critic, s2, False, a) * (1 - terminated)
            delta = target - net(critic, s, False, a)
            sgd_step(critic, 0.5 * delta.pow(2).sum(), alpha_critic)
            delta = delta.item()

            # --- the actor: toward a, if it did better than expected ---------------------------
            if a.variance:
                variance = (1 - a.beta) * variance + a.beta * delta * delta
                times = math.ceil(delta / math.sqrt(variance)) if 0 < delta < math.inf else 0
            else:
                times = int(delta > 0)
            for _ in range(times):
                sgd_step(actor, 0.5 * (net(actor, s, True, a) - act).pow(2).sum(), alpha_actor)

            sq_delta, decisions, s = sq_delta + delta * delta, decisions + 1, s2
            finite = all(p.isfinite().all() for p in actor + critic)
            diverged = not (math.isfinite(delta) and finite)
            over = over or diverged  # a diverged agent is frozen: its episode ends here

        measure, goal = episode_measure(cfg.env.name, steps, terminated, truncated)
        best = min(best, measure) if cfg.env.name == "acrobot" else max(best, measure)
        rows.append(
            {"agent": "cacla", "env": cfg.env.name, "seed": cfg.seed, "episode": episode,
             "steps": measure, "measure": float(measure), "return": ret, "goal": goal, "best": best,
             "critic_error": sq_delta / max(decisions, 1), "fitted_iterations": 0, "epochs": 0,
             "wall_time": time.perf_counter() - started,
             "cpu_time": time.process_time() - cpu_started, "diverged": diverged}
        )  # fmt: skip
        if diverged:
            break
    env.close()
    return pd.DataFrame(rows)
