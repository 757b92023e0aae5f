"""The commands: the only package that imports Hydra.

- :mod:`nfac.cli.errors`: the one error and exit-code policy every command follows
- :mod:`nfac.cli.preflight`: compose and check a command's config before Hydra runs
- :mod:`nfac.cli.compose`: ``conf/`` composed into a run's config (behind ``nfac.config.compose``)
- :mod:`nfac.cli.train`, :mod:`nfac.cli.campaign`, :mod:`nfac.cli.tune`: ``nfac-train``,
  ``nfac-campaign``, ``nfac-tune``; :mod:`nfac.cli.video`: ``nfac-video``
- :mod:`nfac.cli.completion`: shell completion without the internal config groups
"""

from nfac.cli.compose import register_schemas

register_schemas()  # before any command composes conf/
