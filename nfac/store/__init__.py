"""The results store: everything the platform writes, through one atomic writer.

- :mod:`nfac.store.results`: atomic writes, tidy Parquet, JSON, the manifest and provenance
- :mod:`nfac.store.checkpoint`: a population run saved and resumed without pickles
- :mod:`nfac.store.policy`: a run's trained actors, as plain arrays for ``nfac-video``
- :mod:`nfac.store.models`: SB3's final models in a run directory
- :mod:`nfac.store.training`: a run trained into its files with checkpoints (``train_into``)
"""
