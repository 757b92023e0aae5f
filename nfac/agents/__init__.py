"""The agents, each batched over a population and readable in one file."""

from nfac.agents.cacla import CACLA
from nfac.agents.nfac import NFAC
from nfac.agents.random import Random

AGENTS = {"nfac": NFAC, "cacla": CACLA, "random": Random}

__all__ = ["AGENTS", "CACLA", "NFAC", "Random"]
