# PeNFAC: on-policy batches, lambda-returns and GAE, Adam on the penalised sign-of-advantage loss.
# Every setting and its default is in nfac/config/settings.py (PenfacConfig); docs/nfac-family.md
# describes them.
defaults:
  - penfac_schema
  - _self_
