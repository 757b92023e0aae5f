"""The import graph keeps the layers of docs/design.md (section 2): no circle, no import from a
lower layer to a higher one, the libraries each layer must not use kept out; and importing the
settings or the analysis starts neither the engine's libraries nor MuJoCo.

The graph is read from the source with ``ast``: every import statement counts, those inside
functions too (a lazy import that runs up is still a circle, only a later one)."""

from __future__ import annotations

import ast
import graphlib
import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("nfac", "envs", "analysis", "conf", "sweeps")

# docs/design.md section 2: each layer, its modules (a module and everything below it), the
# project layers it may import, and the libraries it must never import.
HYDRA = ("hydra", "omegaconf")
LAYERS: dict[str, tuple[tuple[str, ...], tuple[str, ...], tuple[str, ...]]] = {
    "worlds": (("envs",), (), ("torch", "optuna", "numba", *HYDRA)),
    "settings": (
        ("nfac.config", "nfac.tuned"),
        ("worlds",),
        ("torch", "optuna", "numba", "mujoco", "joblib"),
    ),
    "engine": (("nfac.engine",), ("worlds", "settings"), ("joblib", "optuna", *HYDRA)),
    "reference": (("nfac.reference",), ("worlds", "settings"), ("joblib", "optuna", *HYDRA)),
    "store": (("nfac.store",), ("worlds", "settings", "engine"), ("optuna", *HYDRA)),
    "support": (("nfac.checks", "nfac.progress"), ("worlds", "settings"), ("torch", *HYDRA)),
    "campaign": (
        ("nfac.campaign",),
        ("worlds", "settings", "engine", "store", "support"),
        ("optuna", *HYDRA),
    ),
    "tune": (("nfac.tune",), ("worlds", "settings", "engine", "store", "support"), HYDRA),
    "commands": (
        ("nfac.cli",),
        ("worlds", "settings", "engine", "store", "support", "campaign", "tune"),
        (),
    ),
    "analysis": (
        ("analysis",),
        ("settings",),
        ("torch", "optuna", "numba", "mujoco", "gymnasium", *HYDRA),
    ),
    "data": (("conf", "sweeps"), (), ()),  # YAML read as package resources; no code to import
}
# Hydra's compose API has one home below the commands; hydra.main and the launchers stay there
HYDRA_HOMES = ("nfac.config.composing", "nfac.cli")


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def project_modules() -> dict[str, Path]:
    return {
        _module_name(p): p
        for package in PACKAGES
        for p in sorted((ROOT / package).rglob("*.py"))
        if "__pycache__" not in p.parts
    }


def _is_package(name: str, modules: dict[str, Path]) -> bool:
    return name in modules and modules[name].name == "__init__.py"


def _imports(name: str, path: Path, modules: dict[str, Path]) -> tuple[set[str], set[str]]:
    """The project modules and the outside libraries (top-level names) that ``name`` imports."""
    inside, outside = set(), set()

    def add(target: str) -> None:
        if target.split(".")[0] not in PACKAGES:
            outside.add(target.split(".")[0])
            return
        while target not in modules and "." in target:  # an attribute of a module, not a module
            target = target.rsplit(".", 1)[0]
        if target in modules and target != name:
            inside.add(target)

    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            for alias in node.names:
                add(alias.name)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:  # relative: from the module's own package
                package = name if _is_package(name, modules) else name.rsplit(".", 1)[0]
                up = package.rsplit(".", node.level - 1)[0] if node.level > 1 else package
                base = f"{up}.{base}" if base else up
            for alias in node.names:
                # ``from nfac.engine import kernel`` imports the module nfac.engine.kernel
                child = f"{base}.{alias.name}"
                add(child if child in modules else base)
    return inside, outside


@pytest.fixture(scope="module")
def graph() -> dict[str, tuple[set[str], set[str]]]:
    modules = project_modules()
    return {name: _imports(name, path, modules) for name, path in modules.items()}


def layer_of(module: str) -> str:
    """The layer of a module: the one whose package prefix is the longest match."""
    best, length = None, -1
    for layer, (prefixes, _, _) in LAYERS.items():
        for prefix in prefixes:
            if (module == prefix or module.startswith(prefix + ".")) and len(prefix) > length:
                best, length = layer, len(prefix)
    assert best is not None, f"{module} is in no layer of docs/design.md: place it in LAYERS"
    return best


def test_the_walk_sees_the_project_and_its_imports(graph):
    # the walk itself: it finds the modules and reads a plain, a lazy and a from-package import
    assert {"nfac.config", "nfac.engine.fit", "envs.tasks", "analysis.load", "conf"} <= set(graph)
    assert "nfac.engine.kernel" in graph["nfac.engine.fit"][0]  # from nfac.engine import kernel
    assert "nfac.store.training" in graph["nfac.campaign.worker"][0]  # from ... import
    assert "nfac.config.composing" in graph["nfac.config"][0]  # inside compose: lazy
    assert "nfac.engine.fit" in graph["nfac.campaign.run"][0]  # inside run_campaign: lazy
    assert "torch" in graph["nfac.engine.fit"][1]
    assert "hydra" in graph["nfac.config.composing"][1]


def test_every_module_is_in_one_layer(graph):
    for module in graph:
        layer_of(module)


def test_no_module_imports_in_a_circle(graph):
    sorter = graphlib.TopologicalSorter({m: inside for m, (inside, _) in graph.items()})
    try:
        sorter.prepare()
    except graphlib.CycleError as e:
        pytest.fail(f"an import circle: {' -> '.join(e.args[1])}")


def test_no_layer_imports_a_higher_one(graph):
    wrong = []
    for module, (inside, _) in sorted(graph.items()):
        layer = layer_of(module)
        allowed = {layer, *LAYERS[layer][1]}
        wrong += [
            f"{module} ({layer}) imports {target} ({layer_of(target)})"
            for target in sorted(inside)
            if layer_of(target) not in allowed
        ]
    assert not wrong, "imports against docs/design.md section 2:\n" + "\n".join(wrong)


def test_no_layer_imports_a_library_it_must_not(graph):
    wrong = []
    for module, (_, outside) in sorted(graph.items()):
        never = set(LAYERS[layer_of(module)][2])
        wrong += [f"{module} imports {lib}" for lib in sorted(outside & never)]
        if outside & set(HYDRA) and not module.startswith(HYDRA_HOMES):
            wrong.append(f"{module} imports Hydra outside {', '.join(HYDRA_HOMES)}")
    assert not wrong, "\n".join(wrong)


def _loaded(code: str, libraries: tuple[str, ...]) -> list[str]:
    """The ``libraries`` a fresh interpreter has in ``sys.modules`` after running ``code``."""
    listing = f"print(json.dumps([m for m in {libraries!r} if m in sys.modules]))"
    probe = f"{code}\nimport json, sys\n{listing}"
    out = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, cwd=ROOT, timeout=120
    )
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.splitlines()[-1])


ENGINE_LIBRARIES = ("torch", "optuna", "numba", "mujoco")


def test_importing_the_settings_loads_no_engine_library_and_no_mujoco():
    assert _loaded("import nfac.config", (*ENGINE_LIBRARIES, "hydra")) == []
    # the world registry (envs.tasks) is the worlds' rules, not their physics
    assert _loaded("from envs.tasks import TASKS", ENGINE_LIBRARIES) == []


def test_composing_a_run_loads_no_engine_library():
    code = (
        "import nfac.config\nassert nfac.config.compose('cacla', 'cartpole').agent.epsilon == 0.1"
    )
    assert _loaded(code, (*ENGINE_LIBRARIES, "nfac.tune", "nfac.cli")) == []


def test_the_analysis_and_its_provenance_table_load_no_mujoco():
    code = (
        "import analysis\n"
        "from analysis.defaults import differences\n"
        "run = {'agent': {'name': 'nfac', 'gamma': 0.5}, 'env': {'name': 'acrobot'}}\n"
        "assert list(differences(run).setting) == ['agent.gamma']"
    )
    assert _loaded(code, ENGINE_LIBRARIES) == []


def test_importing_envs_registers_the_gymnasium_ids_without_starting_mujoco():
    code = (
        "import gymnasium as gym, envs\n"
        "assert {'nfac/Acrobot-v0', 'nfac/Cartpole-v0'} <= set(gym.registry)"
    )
    assert _loaded(code, ("mujoco",)) == []
    # and the README's use works: make the env, step it
    code = (
        "import gymnasium as gym, envs\n"
        "env = gym.make('nfac/Cartpole-v0')\n"
        "obs, _ = env.reset(seed=0)\n"
        "assert env.step(env.action_space.sample())[0].shape == obs.shape == (4,)"
    )
    assert _loaded(code, ("mujoco",)) == ["mujoco"]
