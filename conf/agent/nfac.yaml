# Neural Fitted Actor-Critic. Every setting and its default is in nfac/config/settings.py (NfacConfig);
# `nfac-train --cfg job` shows them, docs/fidelity.md relates the switches to the original code.
defaults:
  - nfac_schema
  - _self_
