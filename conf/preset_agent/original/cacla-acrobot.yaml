defaults:
  - original/cacla@_here_
  - _self_
