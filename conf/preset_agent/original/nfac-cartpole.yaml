defaults:
  - original/nfac@_here_
  - _self_
