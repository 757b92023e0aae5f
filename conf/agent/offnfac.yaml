# Off-policy NFAC(lambda)-V: NFAC's fits on the last K episodes, the critic on lambda-returns.
# Every setting and its default is in nfac/config/settings.py (OffnfacConfig, which extends
# NfacConfig); docs/nfac-family.md describes them.
defaults:
  - offnfac_schema
  - _self_
