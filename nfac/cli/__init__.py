"""The commands: Hydra apps (``hydra.main``) over the layers below. Composing ``conf/`` itself is
the settings floor's (:mod:`nfac.config.composing`); each command registers its own root schema.

- :mod:`nfac.cli.errors`: the one error and exit-code policy every command follows
- :mod:`nfac.cli.preflight`: compose and check a command's config before Hydra runs
- :mod:`nfac.cli.train`, :mod:`nfac.cli.campaign`, :mod:`nfac.cli.tune`: ``nfac-train``,
  ``nfac-campaign``, ``nfac-tune``; :mod:`nfac.cli.video`: ``nfac-video``
- :mod:`nfac.cli.completion`: shell completion without the internal config groups
"""
