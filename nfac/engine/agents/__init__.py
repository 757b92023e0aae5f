"""The agents, each batched over a population and readable in one file."""

from nfac.engine.agents.cacla import CACLA
from nfac.engine.agents.nfac import NFAC
from nfac.engine.agents.random import Random

AGENTS = {"nfac": NFAC, "cacla": CACLA, "random": Random}

__all__ = ["AGENTS", "CACLA", "NFAC", "Random"]
