"""A run's trained actors, saved as plain arrays (``policy.npz``) and rebuilt to act.

The file holds only numbers and strings, written by numpy and read with ``allow_pickle=False``:
opening a policy someone sent you cannot run code. It is self-contained: the actor's shape, the
world and the action repeat are in it, so it does not depend on how configs are laid out.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from nfac.engine.nets import MLP
from nfac.store.results import atomic_write

FILE = "policy.npz"
FORMAT = 1  # bumped when the fields change


class PolicyError(ValueError):
    """An unusable policy file or seed; the message is one line."""


@dataclass(frozen=True)
class Policy:
    """Greedy actors of a population: row p of ``theta`` is seed ``seeds[p]``'s final actor."""

    agent: str
    world: str
    integrator: str
    decision_each: int
    seeds: np.ndarray  # [P] int64
    theta: np.ndarray  # [P, D] float64
    net: MLP

    def act(self, seed: int, obs: np.ndarray) -> np.ndarray:
        """The greedy action ``[1]`` of seed ``seed``'s actor (no exploration)."""
        row = self.row(seed)
        x = torch.from_numpy(np.asarray(obs, dtype=np.float64).reshape(1, 1, -1))
        theta = torch.from_numpy(self.theta[row : row + 1])
        return self.net.output(theta, x)[0, 0].numpy().copy()

    def row(self, seed: int) -> int:
        found = np.flatnonzero(self.seeds == seed)
        if not len(found):
            lo, hi = self.seeds.min(), self.seeds.max()
            raise PolicyError(f"seed {seed} is not in this run; its seeds are {lo}-{hi}")
        return int(found[0])


def arrays(agent, cfg, seeds: np.ndarray) -> dict[str, np.ndarray] | None:
    """The agents' actors as the file's arrays; ``None`` for an agent without one (random)."""
    theta = getattr(agent, "theta_actor", None)
    if theta is None:  # the random baseline
        return None
    net: MLP = agent.actor
    return {
        "format": np.int64(FORMAT),
        "agent": np.str_(cfg.agent.name),
        "world": np.str_(cfg.env.name),
        "integrator": np.str_(cfg.env.integrator),
        "decision_each": np.int64(cfg.agent.decision_each),
        "seeds": np.asarray(seeds, dtype=np.int64),
        "theta_actor": theta.detach().numpy().astype(np.float64),
        "inputs": np.int64(net.inputs),
        "hidden": np.int64(net.hidden),
        "outputs": np.int64(net.outputs),
    }


def write(path: str | Path, data: dict[str, np.ndarray]) -> None:
    """``arrays`` into a ``.npz`` file at ``path`` (not atomic: ``save`` and the run writer are)."""
    with open(path, "wb") as f:
        np.savez_compressed(f, **data)


def save(path: Path, agent, cfg, seeds: np.ndarray) -> bool:
    """Write the agents' actors to ``path``; False (nothing written) for an agent without one."""
    data = arrays(agent, cfg, seeds)
    if data is None:
        return False
    atomic_write(Path(path), lambda tmp: write(tmp, data))
    return True


def combine(parts: list[Policy]) -> Policy:
    """One policy of the seeds of several (a campaign run's chunks), in seed order."""
    first = parts[0]
    for other in parts[1:]:
        same = (other.agent, other.world, other.integrator, other.decision_each) == (
            first.agent,
            first.world,
            first.integrator,
            first.decision_each,
        )
        if not same or other.net.size != first.net.size:
            raise PolicyError(
                f"the chunks' policies are of different runs ({first.agent} on "
                f"{first.world} and {other.agent} on {other.world})"
            )
    seeds = np.concatenate([p.seeds for p in parts])
    theta = np.concatenate([p.theta for p in parts])
    keep = np.argsort(seeds, kind="stable")
    return Policy(
        first.agent,
        first.world,
        first.integrator,
        first.decision_each,
        seeds[keep],
        theta[keep],
        first.net,
    )


def load(path: str | Path) -> Policy:
    """A policy file, or a run directory holding ``policy.npz``."""
    path = Path(path)
    if path.is_dir():
        path = path / FILE
    if not path.is_file():
        raise PolicyError(
            f"no {FILE} in {path.parent}: it is written by nfac-train at the end of a run "
            "(the random agent has none)"
        )
    try:
        with np.load(path, allow_pickle=False) as z:
            if int(z["format"]) != FORMAT:
                raise PolicyError(
                    f"{path} has format {int(z['format'])}; this version reads {FORMAT}"
                )
            net = MLP(int(z["inputs"]), int(z["hidden"]), int(z["outputs"]), squash_output=True)
            theta = z["theta_actor"]
            if theta.shape != (len(z["seeds"]), net.size):
                raise PolicyError(
                    f"{path}: theta_actor has shape {theta.shape}, not [seeds, {net.size}]"
                )
            return Policy(
                str(z["agent"]),
                str(z["world"]),
                str(z["integrator"]),
                int(z["decision_each"]),
                z["seeds"],
                theta,
                net,
            )
    except (KeyError, ValueError, OSError) as e:
        if isinstance(e, PolicyError):
            raise
        raise PolicyError(
            f"{path} is not a readable policy file ({type(e).__name__}: {e})"
        ) from None
