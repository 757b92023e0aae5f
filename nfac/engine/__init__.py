"""The engine: everything that trains, in torch and numpy only (no Hydra, no files).

- :mod:`nfac.engine.population`: ``PopulationRun``, P agents trained together in one process
- :mod:`nfac.engine.agents`: NFAC, CACLA and the random baseline, batched over a population
- :mod:`nfac.engine.fit`, :mod:`nfac.engine.kernel`, :mod:`nfac.engine.rprop`: NFAC's Rprop fits
  (torch, or one compiled call per fit)
- :mod:`nfac.engine.nets`: the stacked ``[P, D]`` networks
- :mod:`nfac.engine.buffer`, :mod:`nfac.engine.explore`, :mod:`nfac.engine.inputs`: episodes,
  each agent's random streams and exploration, what an agent sees
- :mod:`nfac.engine.threads`: one compute thread per worker process
"""
