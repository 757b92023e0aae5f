"""Neural Fitted Actor-Critic (Zimmer, Boniface & Dutech 2016) for one seed, in one page.

A readable specification of what the population engine (nfac/engine/population.py,
nfac/engine/agents/nfac.py) computes for one agent, and the oracle tests/test_reference.py holds
the engine to. After each episode, on that episode's transitions only:

  1. actor first: delta = r + gamma V(s') (1 - absorbing) - V(s) with the critic before this
     update; fit the actor by iRprop- toward the executed action a where delta > 0 and toward
     its own output pi(s) where delta <= 0 (eq. 5; that term is off without
     actor_on_nonpositive);
  2. critic second, fitted V iterations: targets r + gamma V_k(s') (1 - absorbing), V_{k+1}
     fitted by iRprop- from a fresh initialisation, until the fit error changes by less than
     iteration_tolerance twice in a row, or fitted_iterations.

Covered: the default preset (NfacConfig in nfac/config/settings.py, conf/per_world/) and the
switches ``discount``, ``actor_on_nonpositive``, ``critic_from_scratch`` and
``persist_actor_rprop``. The others (FANN's fit rules, LeCun units, the extra inputs,
``critic_selection=best``: see ``FIXED``, hence not ``preset=original``) raise a ``ValueError``
naming the switch.
``fit_backend`` says how the engine computes, not what: it is ignored.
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

INIT_SCALE, RESTART_SCALE = 0.1, 0.025  # uniform initial weights; the critic's restarts
FIXED = {  # switches the reference does not implement: the only value it runs
    "rprop": "irprop-",
    "error_function": "squared",
    "fann_convergence": False,
    "critic_selection": "last",
    "clip_derivative": False,
    "lecun": False,
    "standard_score": False,
    "time_input": False,
}


# --- the networks: one hidden layer as four explicit tensors -----------------------------------
def init_net(rng: np.random.Generator, inputs: int, hidden: int, scale: float) -> list:
    """[W1 (inputs x hidden), b1, W2 (hidden x 1), b2], uniform in [-scale, scale], drawn as
    one flat vector in the engine's order (nfac/engine/nets.py): the same draws, the same
    weights."""
    flat = torch.from_numpy(rng.uniform(-scale, scale, (inputs + 2) * hidden + 1))
    shapes = [(inputs, hidden), (hidden,), (hidden, 1), (1,)]
    parts = zip(flat.split([math.prod(shape) for shape in shapes]), shapes, strict=True)
    return [p.reshape(shape).clone().requires_grad_() for p, shape in parts]


def net(params: list, x: torch.Tensor, squash: bool) -> torch.Tensor:
    """Hidden units tanh(z / 2); a tanh output (the actor) or a linear one (the critic).

    tanh(z / 2) is computed as 2 sigmoid(z) - 1, as the engine does: the same function, but the
    sigmoid's derivative s (1 - s) stays nonzero deep into negative saturation, where 1 - tanh^2
    has rounded to 0, and iRprop- moves a weight by a whole step however small its gradient."""
    w1, b1, w2, b2 = params
    y = (2 * torch.sigmoid(x @ w1 + b1) - 1) @ w2 + b2
    return torch.tanh(y) if squash else y


# --- a full-batch iRprop- fit ------------------------------------------------------------------
def rprop(params: list) -> torch.optim.Rprop:
    """iRprop- with FANN's constants: torch's Rprop is exactly the rule of nfac/engine/rprop.py."""
    return torch.optim.Rprop(params, lr=0.1, etas=(0.5, 1.2), step_sizes=(0.0, 50.0))


def fit(params, opt, x, y, squash: bool, tolerance: float, max_epochs: int):
    """Fit ``net(params, x)`` to ``y`` on 1/2 sum (y - net)^2, one iRprop- step per epoch, until
    the MSE changes by less than ``tolerance`` twice in a row, falls below it, or the cap.
    Returns (epochs, the last epoch's MSE, measured before its step; whether it diverged)."""
    if len(x) == 0:
        return 0, math.nan, False
    epochs, mse, calm = 0, math.nan, 0
    while epochs < max_epochs:
        epochs += 1
        err = y - net(params, x, squash)
        previous, mse = mse, err.pow(2).mean().item()
        opt.zero_grad()
        (0.5 * err.pow(2).sum()).backward()
        opt.step()
        calm = calm + 1 if abs(mse - previous) < tolerance else 0  # never at epoch 1 (NaN)
        if not math.isfinite(mse) or calm >= 2 or mse < tolerance:
            break
    diverged = not (math.isfinite(mse) and all(p.isfinite().all() for p in params))
    return epochs, mse, diverged


def train(cfg: TrainConfig) -> pd.DataFrame:
    """Train NFAC for the seed ``cfg.seed`` for ``cfg.episodes`` episodes; one row per episode,
    with the columns of nfac/engine/population.py."""
    a = cfg.agent
    if a.name != "nfac" or cfg.population != 1:
        raise ValueError("the NFAC reference trains one seed of agent=nfac: population=1")
    for switch, value in FIXED.items():
        if getattr(a, switch) != value:
            raise ValueError(f"{switch}={getattr(a, switch)} not covered by the reference")
    started, cpu_started = time.perf_counter(), time.process_time()

    # --- random streams: SeedSequence(seed) spawns the world's, exploration's and init's -------
    world_rng, explore_rng, init_rng = map(
        np.random.default_rng, np.random.SeedSequence(cfg.seed).spawn(3)
    )
    env = gym.make(IDS[cfg.env.name], integrator=cfg.env.integrator)
    env.np_random = world_rng  # the world's random start (the cartpole's push)
    actor = init_net(init_rng, 4, a.actor_hidden, INIT_SCALE)  # the actor first
    critic = init_net(init_rng, 4, a.critic_hidden, INIT_SCALE)
    actor_opt = rprop(actor)  # kept across episodes only with persist_actor_rprop

    rows, best = [], -1 if cfg.env.name == "cartpole" else MAX_STEPS
    for episode in range(1, cfg.episodes + 1):
        # --- act for one episode, each action held for decision_each physics steps ------------
        s, _ = env.reset()
        steps, ret, over, transitions = 0, 0.0, False, []
        while not over:
            with torch.no_grad():
                u = net(actor, torch.from_numpy(s), True).item()
            act, explored = explore(u, cfg.env.exploration, a, explore_rng)
            s2, r, discount, k, raw, terminated, truncated = hold(env, act, a)
            steps, ret, over = steps + k, ret + raw, terminated or truncated
            transitions.append((s, [act], [explored], [r], [discount], s2, [float(terminated)]))
            s = s2
        measure, goal = episode_measure(cfg.env.name, steps, terminated, truncated)
        best = min(best, measure) if cfg.env.name == "acrobot" else max(best, measure)

        # --- update 1, the actor: eq. 5, with delta from the critic before this update --------
        S, A, EXPLORED, R, D, S2, ABSORBING = (
            torch.tensor(np.array(column)) for column in zip(*transitions, strict=True)
        )
        with torch.no_grad():
            target = R + D * net(critic, S2, False) * (1 - ABSORBING)
            improved = target - net(critic, S, False) > 0
        use = improved[:, 0] | a.actor_on_nonpositive
        x = S[use]
        # toward a where it did better than expected, else toward pi(s) (a is pi(s) too where it
        # was the greedy action). pi(s) is computed as the fit's first epoch computes it, so its
        # error is exactly 0: iRprop- follows gradient signs only, and a rounding difference
        # between two computations of pi(s) would move weights by whole steps.
        with torch.no_grad():
            y = torch.where((improved & EXPLORED)[use], A[use], net(actor, x, True))
        if not a.persist_actor_rprop:
            actor_opt = rprop(actor)  # a fresh Rprop state for every fit
        epochs, _, diverged = fit(actor, actor_opt, x, y, True, a.actor_tolerance, a.actor_epochs)
        epochs = 0 if diverged else epochs  # (the engine counts no epochs of a diverged fit)

        # --- update 2, the critic: fitted V iterations, each an iRprop- fit to r + gamma V_k(s')
        iteration, error, calm = 0, math.nan, 0
        while not diverged:
            with torch.no_grad():
                target = R + D * net(critic, S2, False) * (1 - ABSORBING)
            if a.critic_from_scratch:
                critic = init_net(init_rng, 4, a.critic_hidden, RESTART_SCALE)
            iteration += 1
            n, mse, diverged = fit(
                critic, rprop(critic), S, target, False, a.critic_tolerance, a.critic_epochs
            )
            if diverged:  # the agent is frozen (the engine counts no epochs of this fit)
                break
            epochs += n
            calm = calm + 1 if abs(mse - error) < a.iteration_tolerance else 0
            error = mse
            if calm >= 2 or iteration >= a.fitted_iterations:
                break

        rows.append(
            {"agent": "nfac", "env": cfg.env.name, "seed": cfg.seed, "episode": episode,
             "steps": measure, "measure": float(measure), "return": ret, "goal": goal,
             "best": best, "critic_error": error,
             "fitted_iterations": iteration, "epochs": epochs,
             "wall_time": time.perf_counter() - started,
             "cpu_time": time.process_time() - cpu_started, "diverged": diverged}
        )  # fmt: skip
        if diverged:  # a diverged agent is frozen: no further episodes
            break
    env.close()
    return pd.DataFrame(rows)
