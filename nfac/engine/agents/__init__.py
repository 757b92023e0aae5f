"""The agents, each batched over a population and readable in one file."""

from nfac.engine.agents.cacla import CACLA
from nfac.engine.agents.nfac import NFAC
from nfac.engine.agents.offnfac import OffNFAC
from nfac.engine.agents.penfac import PeNFAC
from nfac.engine.agents.random import Random

# the engine class that trains each agent, by name (nfac.config.AGENT_CONFIGS: its settings)
AGENT_CLASSES = {
    "nfac": NFAC,
    "cacla": CACLA,
    "random": Random,
    "offnfac": OffNFAC,
    "penfac": PeNFAC,
}

__all__ = ["AGENT_CLASSES", "CACLA", "NFAC", "OffNFAC", "PeNFAC", "Random"]
