# @package _global_
# The authors' original code, as it ran (docs/fidelity.md): every fidelity switch set as the
# original set it, from conf/preset_agent/original/<agent>-<world>.yaml.
preset: original
