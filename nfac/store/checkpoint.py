"""Checkpoints that load without executing anything: arrays in a NumPy ``.npz`` file read with
``allow_pickle=False``, everything else as plain JSON inside it.

A checkpoint holds a run's config, its seeds and its *state tree*: ``PopulationRun`` walked
recursively through the objects' ``__getstate__`` (their ``__dict__``, minus what a class declares
transient). Leaves are torch tensors and NumPy arrays (stored as arrays), NumPy random generators
(their bit generator's state), and scalars and strings; lists, tuples and dicts are walked.
Anything else (MuJoCo models, functions, ufuncs) is structure that a run rebuilds from its config.

Resuming builds a fresh ``PopulationRun(cfg, seeds)`` and loads the leaves into it in place, so
aliases stay aliases (two agents' views of one tensor, a generator shared by two objects). Nothing
names an attribute: state that an agent gains later is saved and restored without a change here.
"""

from __future__ import annotations

import dataclasses
import functools
import io
import json
import types
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import torch

from nfac.config import TrainConfig
from nfac.engine.population import PopulationRun

FORMAT = 1
TREE = "__tree__"  # the JSON part, stored as bytes among the arrays


# rebuilt from the config, never saved: code and types
STRUCTURE = (
    type,
    types.ModuleType,
    types.FunctionType,
    types.MethodType,
    types.BuiltinFunctionType,
    functools.partial,
    np.ufunc,
)


class CheckpointError(ValueError):
    """A checkpoint that cannot be used (damaged, foreign, or holding a pickle)."""


# --- saving -------------------------------------------------------------------------------------


class _Saver:
    def __init__(self) -> None:
        self.arrays: dict[str, np.ndarray] = {}
        self.seen: set[int] = set()

    def array(self, value: np.ndarray) -> str:
        if value.dtype.hasobject:
            raise CheckpointError(f"cannot checkpoint an object array ({value.dtype})")
        key = f"a{len(self.arrays)}"
        self.arrays[key] = np.ascontiguousarray(value)
        return key

    def tree(self, obj: Any) -> Any:
        if obj is None or isinstance(obj, bool | int | float | str):
            return obj
        if isinstance(obj, np.generic):
            return {"$scalar": obj.dtype.str, "value": obj.item()}
        if isinstance(obj, np.ndarray):
            return {"$array": self.array(obj)}
        if isinstance(obj, torch.Tensor):
            return {"$tensor": self.array(obj.detach().cpu().numpy())}
        if isinstance(obj, np.random.Generator):
            return {"$rng": _jsonable(obj.bit_generator.state)}
        if isinstance(obj, list | tuple):
            kind = "$list" if isinstance(obj, list) else "$tuple"
            return {kind: [self.tree(v) for v in obj]}
        if isinstance(obj, dict):
            return {"$dict": [[self.tree(k), self.tree(v)] for k, v in obj.items()]}
        state = _state(obj)
        if state is None or id(obj) in self.seen:  # structure, or an object already walked
            return {"$skip": type(obj).__name__}
        self.seen.add(id(obj))
        return {"$object": type(obj).__name__, "attrs": {k: self.tree(v) for k, v in state.items()}}


def _state(obj: Any) -> dict[str, Any] | None:
    """An object's state as its class declares it (``__getstate__``), or None for objects that
    are structure: C extension types, functions, modules, classes."""
    if isinstance(obj, STRUCTURE) or not hasattr(obj, "__dict__"):
        return None
    if (type(obj).__module__ or "").split(".")[0] == "mujoco":
        return None
    state = obj.__getstate__()
    return state if isinstance(state, dict) else None


def _jsonable(state: dict) -> dict:
    """A bit generator's state with its NumPy integers as Python ints (exact in JSON)."""
    return json.loads(json.dumps(state, default=lambda v: v.tolist()))


def save(run: PopulationRun, path: str | Path) -> None:
    """Write ``run``'s checkpoint to ``path`` (an ``.npz`` file)."""
    if not run.resumable:
        raise CheckpointError(
            f"a run on {run.cfg.env.world} cannot be checkpointed: its world's state lives "
            "inside Gymnasium's envs"
        )
    saver = _Saver()
    tree = {
        "format": FORMAT,
        "config": dataclasses.asdict(run.cfg),
        "seeds": [int(s) for s in run.seeds],
        "state": saver.tree(run),
    }
    text = json.dumps(tree).encode()
    with open(path, "wb") as f:
        np.savez(f, **saver.arrays, **{TREE: np.frombuffer(text, dtype=np.uint8)})


# --- loading ------------------------------------------------------------------------------------


def load(cfg: TrainConfig, seeds: list[int], path: str | Path) -> PopulationRun:
    """The run of ``cfg`` and ``seeds`` continued from the checkpoint at ``path``. Raises
    ``CheckpointError`` if the file is not a checkpoint of this run; nothing in it is executed
    (NumPy refuses pickled arrays)."""
    try:
        with np.load(path, allow_pickle=False) as npz:
            arrays = {k: npz[k] for k in npz.files}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as e:
        raise CheckpointError(f"not a readable checkpoint ({type(e).__name__}: {e})") from None
    try:
        tree = json.load(io.BytesIO(arrays.pop(TREE).tobytes()))
    except (KeyError, ValueError) as e:
        raise CheckpointError(f"checkpoint without its state ({type(e).__name__})") from None
    if tree.get("format") != FORMAT:
        raise CheckpointError(f"checkpoint format {tree.get('format')!r}, expected {FORMAT}")
    if tree.get("config") != json.loads(json.dumps(dataclasses.asdict(cfg))) or tree.get(
        "seeds"
    ) != [int(s) for s in seeds]:
        raise CheckpointError("the checkpoint is of another run (config or seeds differ)")
    run = PopulationRun(cfg, seeds=list(seeds))
    _Loader(arrays).into(run, tree["state"])
    return run


class _Loader:
    def __init__(self, arrays: dict[str, np.ndarray]) -> None:
        self.arrays = arrays

    def into(self, obj: Any, node: dict) -> None:
        """Load an ``$object`` node's attributes into ``obj`` (in place where possible)."""
        state = _state(obj)
        if state is None or node.get("$object") != type(obj).__name__:
            raise CheckpointError(f"checkpoint does not fit the run at {type(obj).__name__}")
        for name, child in node["attrs"].items():
            current = state.get(name)
            value = self.value(current, child)
            if value is not current:
                object.__setattr__(obj, name, value)

    def value(self, current: Any, node: Any) -> Any:
        """``node``'s value, loaded into ``current`` when it has the same shape (then ``current``
        itself is returned), or built new."""
        if not isinstance(node, dict):
            return node
        if "$skip" in node:
            return current
        if "$object" in node:
            if current is None:
                raise CheckpointError(f"checkpoint holds a {node['$object']} the run does not")
            self.into(current, node)
            return current
        if "$scalar" in node:
            return np.dtype(node["$scalar"]).type(node["value"])
        if "$array" in node or "$tensor" in node:
            saved = self.arrays[node.get("$array", node.get("$tensor"))]
            if "$tensor" in node:
                if isinstance(current, torch.Tensor) and current.shape == saved.shape:
                    current.copy_(torch.from_numpy(saved))
                    return current
                return torch.from_numpy(saved.copy())
            if isinstance(current, np.ndarray) and current.shape == saved.shape:
                current[...] = saved
                return current
            return saved.copy()
        if "$rng" in node:
            rng = current if isinstance(current, np.random.Generator) else _new_rng(node["$rng"])
            rng.bit_generator.state = node["$rng"]
            return rng
        if "$list" in node or "$tuple" in node:
            items = node.get("$list", node.get("$tuple"))
            same = isinstance(current, list | tuple) and len(current) == len(items)
            values = [self.value(current[i] if same else None, v) for i, v in enumerate(items)]
            if "$list" in node and isinstance(current, list) and same:
                current[:] = values
                return current
            return values if "$list" in node else tuple(values)
        if "$dict" in node:
            pairs = [(_key(self.value(None, k)), v) for k, v in node["$dict"]]
            old = current if isinstance(current, dict) else {}
            values = {k: self.value(old.get(k), v) for k, v in pairs}
            if isinstance(current, dict):
                current.clear()
                current.update(values)
                return current
            return values
        raise CheckpointError(f"unknown checkpoint node {sorted(node)}")


def _key(value: Any) -> Any:
    return tuple(value) if isinstance(value, list) else value


def _new_rng(state: dict) -> np.random.Generator:
    bit_generator = getattr(np.random, state["bit_generator"], None)
    if not (isinstance(bit_generator, type) and issubclass(bit_generator, np.random.BitGenerator)):
        raise CheckpointError(f"unknown bit generator {state['bit_generator']!r}")
    return np.random.Generator(bit_generator())
