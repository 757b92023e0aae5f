# CACLA (Van Hasselt & Wiering 2007), online. Every setting and its default is in
# nfac/config/settings.py (CaclaConfig); `nfac-train --cfg job agent=cacla` shows them.
defaults:
  - cacla_schema
  - _self_
