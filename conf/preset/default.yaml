# @package _global_
# This platform's own defaults (conf/agent/, conf/per_world/). docs/fidelity.md lists how they
# differ from the original code; preset=original runs the original.
preset: default
