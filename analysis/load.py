"""Read the results store into one tidy frame, refusing anything that is not what it claims to be.

Accepted inputs: run directories (``results.parquet`` + ``manifest.json``), campaign directories
(``manifest.json`` + ``chunks/*.parquet``), directories holding either further down, Parquet files,
and globs of any of these. Directories with tuning output (``tuning_summary.json``, ``plots/*.png``,
directly or in ``tuning/``) contribute a tuning section.

Every problem raises :class:`ResultsError` with a one-line message: which file, what is wrong,
how to fix it.
"""

from __future__ import annotations

import glob
import json
import os
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow.parquet as pq

from analysis.manifests import Coverage, coverage, distinguish, recorded_label
from analysis.spec import ENVS, add_tasks

PathLike = str | os.PathLike[str]

# Column -> expected kind. Required columns must be present; optional ones are checked if present.
REQUIRED = {
    "agent": "string",
    "env": "string",
    "seed": "integer",
    "episode": "integer",
    "steps": "integer",
    "goal": "bool",
}
OPTIONAL = {
    "best": "number",
    "measure": "number",
    "diverged": "bool",
    "label": "string",
    "variant": "string",
}

RUN = ["env", "agent", "label", "seed"]  # one run; `label` defaults to the agent name
CURVE = ["env", "agent", "label"]  # one curve in the figures = all runs of a label


class ResultsError(Exception):
    """Unusable results. The message is a single line naming the file, the problem and the fix."""

    def __init__(self, message: str) -> None:
        super().__init__(" ".join(str(message).split()))  # collapse any newline from a library


@dataclass(frozen=True)
class Manifest:
    path: Path
    data: dict[str, Any]


@dataclass(frozen=True)
class Tuning:
    path: Path
    summary: dict[str, Any]
    plots: tuple[Path, ...]


@dataclass(frozen=True)
class ResultsStore:
    """Everything the report needs from disk: the tidy frame and its provenance, and how much of
    each campaign is there (``coverage``, one per campaign directory)."""

    frame: pd.DataFrame
    files: tuple[Path, ...]
    manifests: tuple[Manifest, ...]
    tuning: tuple[Tuning, ...]
    coverage: tuple[Coverage, ...] = ()
    variants: tuple[str, ...] = ()  # per file: the variant its path or manifest gives it


# paths, (label or None, path) pairs, or a mapping {label: path}
Sources = PathLike | Iterable[PathLike | tuple[str | None, PathLike]] | Mapping[str, PathLike]


def load_store(paths: Sources) -> ResultsStore:
    """Load results, manifests and tuning output from directories, Parquet files or globs;
    ``(label, path)`` pairs or a mapping ``{label: path}`` name each path's variant."""
    targets = _expand(paths)
    files, given = find_result_files(targets)
    homes = [_manifest_path(f) for f in files]
    manifests = {h: Manifest(h, _read_json(h)) for h in dict.fromkeys(homes) if h is not None}
    for m in manifests.values():  # the Gymnasium tasks they trained on: how each is judged
        add_tasks(m.data.get("worlds") or {})
    parts = [_check_schema(_read_parquet(f), f) for f in files]
    variants = _variants(parts, homes, manifests, given)
    for part, name in zip(parts, variants, strict=True):
        if "variant" not in part.columns:
            part["variant"] = name
    return ResultsStore(
        frame=_combine(parts, files),
        files=tuple(files),
        manifests=tuple(manifests.values()),
        tuning=tuple(find_tuning(t for _, t in targets)),
        coverage=tuple(_coverage(parts, homes, manifests)),
        variants=tuple(variants),
    )


def load_results(paths: Sources) -> pd.DataFrame:
    """The tidy results frame of a campaign (or runs, Parquet files, globs): one row per run and
    episode, every file checked and combined. For example::

        from analysis import load_results

        frame = load_results("runs/quick")  # a directory, files, or a list of either
        frame.groupby(["env", "label", "episode"])["best"].median()  # Figure 2's median lines
        both = load_results({"untuned": "runs/quick", "tuned": "runs/tuned"})  # two variants

    Columns, in this order: ``env``, ``agent``, ``label`` (the curve: the agent, or
    ``"agent (variant)"`` where the agent's runs hold several variants), ``seed`` (these four
    name a run), ``episode`` (1 to N, none missing), ``steps`` (Acrobot: steps to reach the goal,
    Cartpole: steps the pole stayed up), ``goal`` (bool), ``best`` (the run's best-so-far steps),
    ``diverged`` (bool), ``variant`` (what distinguishes the run: the label given for its path,
    or its manifest's, see :mod:`analysis.manifests`; ``""`` for the plain defaults); then
    whatever else the writer stored (nfac-train: measure, return, critic_error,
    fitted_iterations, epochs, wall_time, cpu_time), and ``population`` (the seeds of the run's
    results file, which trained together in one process). Unusable input raises
    :class:`ResultsError`; :func:`load_store` adds manifests, tuning and each campaign's
    coverage.
    """
    return load_store(paths).frame


# --- finding files ---------------------------------------------------------------------------


def _expand(paths: Sources) -> list[tuple[str | None, Path]]:
    """Arguments -> (label or None, existing path), with globs expanded (quoted globs reach us
    unexpanded). An existing path is a path, whatever its characters: a Hydra sweep point's
    directory has brackets."""
    if isinstance(paths, Mapping):
        sources = [(str(label), path) for label, path in paths.items()]
    else:
        items = [paths] if isinstance(paths, str | os.PathLike) else list(paths)
        sources = [item if isinstance(item, tuple) else (None, item) for item in items]
    out: list[tuple[str | None, Path]] = []
    for label, raw in sources:
        text = os.fspath(raw)
        if Path(text).exists():
            out.append((label, Path(text)))
        elif any(ch in text for ch in "*?["):
            matches = [Path(m) for m in sorted(glob.glob(text, recursive=True))]
            matches = [m for m in matches if m.is_dir() or m.suffix == ".parquet"]
            if not matches:
                raise ResultsError(
                    f"{text}: the pattern matches no directory or .parquet file; check the path"
                )
            out.extend((label, m) for m in matches)
        else:
            raise ResultsError(f"{text}: no such file or directory; check the path")
    if not out:
        raise ResultsError("no input given; pass run or campaign directories or .parquet files")
    return out


def find_result_files(
    targets: Iterable[tuple[str | None, Path]],
) -> tuple[list[Path], list[str | None]]:
    """All Parquet files under the targets, each once, in a stable order, with the label given
    for the target each was found under (the first, for a file found twice)."""
    found: dict[Path, str | None] = {}
    targets = list(targets)
    for label, target in targets:
        for f in _parquet_files(target):
            found.setdefault(f.resolve(), label)  # a file passed twice is read once
    if not found:
        names = ", ".join(str(t) for _, t in targets)
        raise ResultsError(
            f"{names}: no results found (no results.parquet or chunks/*.parquet); "
            "point nfac-report at a run or campaign directory written by nfac-train"
        )
    return list(found), list(found.values())


def _parquet_files(target: Path) -> list[Path]:
    if target.is_file():
        if target.suffix != ".parquet":
            raise ResultsError(
                f"{target}: not a .parquet file; pass a run or campaign directory or .parquet files"
            )
        return [target]
    found = _results_in(target)
    if not found:  # e.g. a directory of run directories (a Hydra multirun)
        found = sorted(target.rglob("results.parquet")) + sorted(target.rglob("chunks/*.parquet"))
    # Skip hidden temporaries left by atomic writes (".x.parquet" before the rename).
    found = [f for f in found if not f.name.startswith(".")]
    if not found and not _tuning_dirs(target):
        raise ResultsError(
            f"{target}: no results found (expected results.parquet or chunks/*.parquet here or "
            "below); point nfac-report at a run or campaign directory written by nfac-train"
        )
    return found


def _results_in(directory: Path) -> list[Path]:
    direct = [directory / "results.parquet"] if (directory / "results.parquet").is_file() else []
    return direct + sorted((directory / "chunks").glob("*.parquet"))


def _manifest_path(file: Path) -> Path | None:
    """The manifest beside a results file (run dir) or above its chunks/ (campaign dir)."""
    home = file.parent.parent if file.parent.name == "chunks" else file.parent
    path = home / "manifest.json"
    return path if path.is_file() else None


def _variants(
    parts: list[pd.DataFrame],
    homes: list[Path | None],
    manifests: dict[Path, Manifest],
    given: list[str | None],
) -> list[str]:
    """Each file's variant: the label given for its path, else its manifest's (told apart where
    one label covers different configs, :func:`analysis.manifests.distinguish`), else ``""``."""
    paths = list(manifests)
    runs = [set() for _ in paths]
    for part, home in zip(parts, homes, strict=True):
        if home is not None:
            runs[paths.index(home)] |= set(zip(part["agent"], part["env"], strict=True))
    data = [manifests[p].data for p in paths]
    names = dict(
        zip(paths, distinguish([recorded_label(d) for d in data], data, runs), strict=True)
    )
    return [
        label if label is not None else names.get(home, "") if home is not None else ""
        for label, home in zip(given, homes, strict=True)
    ]


def _coverage(
    parts: list[pd.DataFrame], homes: list[Path | None], manifests: dict[Path, Manifest]
) -> list[Coverage]:
    """How much of each campaign (a manifest that defines its runs) its results hold."""
    present: dict[Path, dict[tuple[str, str, int], int]] = {}
    for part, home in zip(parts, homes, strict=True):
        if home is None:
            continue
        lengths = part.groupby(["agent", "env", "seed"])["episode"].max()
        present.setdefault(home, {}).update(lengths.to_dict())
    found = (coverage(path, m.data, present.get(path, {})) for path, m in manifests.items())
    return [c for c in found if c is not None]


def find_tuning(targets: Iterable[Path]) -> list[Tuning]:
    """Tuning output in any target directory or its `tuning/` subdirectory."""
    dirs = dict.fromkeys(d.resolve() for t in targets for d in _tuning_dirs(t))  # each once
    return [
        Tuning(d, _read_json(d / "tuning_summary.json"), tuple(sorted((d / "plots").glob("*.png"))))
        for d in dirs
    ]


def _tuning_dirs(target: Path) -> list[Path]:
    if not target.is_dir():
        return []
    return [d for d in (target, target / "tuning") if (d / "tuning_summary.json").is_file()]


def _read_json(path: Path) -> dict[str, Any]:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise ResultsError(
            f"{path}: not valid JSON ({exc.msg} at line {exc.lineno}); regenerate or repair it"
        ) from exc
    except (OSError, UnicodeDecodeError) as exc:
        raise ResultsError(f"{path}: cannot read it ({exc}); check its permissions") from exc
    if not isinstance(data, dict):
        raise ResultsError(f"{path}: expected a JSON object, found {type(data).__name__}")
    return data


# --- reading and checking --------------------------------------------------------------------


def check_frame(frame: pd.DataFrame, source: str = "<frame>") -> pd.DataFrame:
    """Check an in-memory results frame and add `label`, `variant`, `diverged` and `best`, as on
    loading."""
    return _combine([_check_schema(frame, Path(source))], [Path(source)])


def _combine(parts: list[pd.DataFrame], files: list[Path]) -> pd.DataFrame:
    """One frame of the files' rows, labelled by variant; checks across files (duplicates,
    complete runs, best-so-far), then a tidy column order."""
    frame = pd.concat([p.assign(_file=i) for i, p in enumerate(parts)], ignore_index=True)
    if frame.empty:
        names = ", ".join(str(f) for f in files)
        raise ResultsError(f"{names}: the files hold no rows; the runs wrote nothing yet")
    frame = _with_labels(frame)
    _check_duplicates(frame, files)
    frame = frame.sort_values(RUN + ["episode"], ignore_index=True)
    _check_episodes(frame, files)
    frame = _with_best(frame, files)
    # the seeds that trained together in one process (one results file): the engine's agents
    # share that process's CPU clock (analysis.efficiency)
    frame["population"] = frame.groupby(["_file", "env", "agent"])["seed"].transform("nunique")
    front = RUN + ["episode", "steps", "goal", "best", "diverged", "variant"]
    return frame[front + [c for c in frame.columns if c not in front and c != "_file"]]


def _with_labels(frame: pd.DataFrame) -> pd.DataFrame:
    """The curve of each row: the agent's name while all its runs are one variant (Figure 2's
    three curves), ``"agent (variant)"`` once two of its variants share a world; variants on
    different worlds only (one campaign per Gymnasium task) are one curve. A `label` column
    stays as is."""
    if "variant" not in frame.columns:
        frame["variant"] = ""
    frame["variant"] = frame["variant"].fillna("")
    kinds = frame.drop_duplicates(["agent", "env", "variant"])
    shared = kinds.groupby(["agent", "env"]).size().gt(1).groupby(level="agent").any()
    several = frame["agent"].map(shared).astype(bool)
    named = several & (frame["variant"] != "")
    derived = frame["agent"].where(~named, frame["agent"] + " (" + frame["variant"] + ")")
    frame["label"] = frame["label"].fillna(derived) if "label" in frame.columns else derived
    return frame


def _read_parquet(path: Path) -> pd.DataFrame:
    try:
        return pq.read_table(path).to_pandas()
    except Exception as exc:  # pyarrow raises ArrowInvalid, OSError, ... on corrupt files
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ResultsError(
            f"{path}: cannot read it as Parquet ({reason}); the file is corrupt or truncated — "
            "delete it and re-run the campaign to regenerate it"
        ) from exc


def _check_schema(frame: pd.DataFrame, path: Path) -> pd.DataFrame:
    missing = [c for c in REQUIRED if c not in frame.columns]
    if missing:
        names = ", ".join(repr(c) for c in missing)
        raise ResultsError(
            f"{path}: missing column(s) {names}; results need {', '.join(REQUIRED)} — "
            "was it written by nfac-train? regenerate it with the current version"
        )
    frame = frame.copy()
    for column, kind in {**REQUIRED, **OPTIONAL}.items():
        if column in frame.columns:
            frame[column] = _coerce(frame[column], kind, path)
    for column in ("agent", "env"):
        frame[column] = frame[column].str.strip().str.lower()
    unknown = sorted(set(frame["env"].unique()) - set(ENVS))
    if unknown:
        raise ResultsError(
            f"{path}: unknown env {unknown[0]!r}; the analysis knows {', '.join(ENVS)} "
            "(a Gymnasium task's results need their manifest.json beside them, which says how "
            "the task is judged; for a new world add an EnvSpec to analysis/spec.py)"
        )
    tasks = [e for e in frame["env"].unique() if ENVS[e].measure != "steps"]
    if tasks and "measure" not in frame.columns:
        raise ResultsError(
            f"{path}: the {tasks[0]} results have no 'measure' column; regenerate them"
        )
    for column, low in (("episode", 1), ("steps", 0)):
        bad = frame[column] < low
        if bad.any():
            value = frame.loc[bad, column].iloc[0]
            raise ResultsError(f"{path}: column {column!r} holds {value}, expected >= {low}")
    if "diverged" not in frame.columns:
        frame["diverged"] = False
    return frame


def _coerce(column: pd.Series, kind: str, path: Path) -> pd.Series:
    name = column.name
    if column.empty:  # a run that recorded no episode (a step budget shorter than its first)
        return column.astype(
            {"string": str, "integer": "int64", "number": float, "bool": bool}[kind]
        )
    if column.isna().any():
        row = int(np.flatnonzero(column.isna().to_numpy())[0])
        raise ResultsError(
            f"{path}: column {name!r} has missing values (first at row {row}); "
            "every row needs one — regenerate the file"
        )
    dtype = column.dtype
    if kind == "string" and (
        pd.api.types.is_string_dtype(dtype) or isinstance(dtype, pd.CategoricalDtype)
    ):
        values = column.unique()  # object columns may mix types; check each distinct value once
        if all(isinstance(v, str) for v in values):
            return column.astype(str)
    elif kind == "integer" and pd.api.types.is_integer_dtype(dtype):
        return column.astype("int64")
    elif kind == "number" and pd.api.types.is_numeric_dtype(dtype):
        if not pd.api.types.is_bool_dtype(dtype):
            return column
    elif kind == "bool" and pd.api.types.is_bool_dtype(dtype):
        return column.astype(bool)
    raise ResultsError(
        f"{path}: column {name!r} has dtype {dtype}, expected {kind} values; "
        "regenerate the file with nfac-train"
    )


def _run_text(row: pd.Series) -> str:
    label = "" if row["label"] == row["agent"] else f", label={row['label']}"
    return f"run (agent={row['agent']}, env={row['env']}, seed={row['seed']}{label})"


def _files_holding(rows: pd.DataFrame, files: list[Path]) -> str:
    """The files the rows were read from, each once, for an error message."""
    return " and ".join(str(files[i]) for i in dict.fromkeys(rows["_file"]))


def _check_duplicates(frame: pd.DataFrame, files: list[Path]) -> None:
    dup = frame.duplicated(RUN + ["episode"], keep=False)
    if not dup.any():
        return
    first = frame[dup].iloc[0]
    same = frame[dup].loc[lambda d: (d[RUN + ["episode"]] == first[RUN + ["episode"]]).all(axis=1)]
    where = _files_holding(same, files)
    raise ResultsError(
        f"{where}: duplicate rows for {_run_text(first)} episode {first['episode']} "
        f"({int(dup.sum())} duplicated rows in all); the same run is stored twice — "
        "pass each run or campaign once, delete the duplicate file, or compare them as "
        "variants named on the command line (nfac-report a=DIR b=DIR)"
    )


def _check_episodes(frame: pd.DataFrame, files: list[Path]) -> None:
    """Each run must hold every episode 1..N (no duplicates, so min 1 and max == count)."""
    ep = frame.groupby(RUN, sort=False)["episode"].agg(["min", "max", "size"])
    bad = ep[(ep["min"] != 1) | (ep["max"] != ep["size"])]
    if bad.empty:
        return
    key = bad.index[0]
    row = pd.Series(dict(zip(RUN, key, strict=True)))
    rows = frame[(frame[RUN] == row[RUN]).all(axis=1)]
    where = _files_holding(rows, files)
    lo, hi, n = bad.iloc[0]
    raise ResultsError(
        f"{where}: {_run_text(row)} holds {n} episodes between {lo} and {hi}, not every episode "
        "from 1; part of the run is missing — re-run the campaign to complete it"
    )


def _with_best(frame: pd.DataFrame, files: list[Path]) -> pd.DataFrame:
    """Best-so-far measure per run: running min on lower-is-better worlds, running max
    otherwise; the measure is ``steps`` on the paper's worlds (whole numbers) and ``measure``
    (the return) on a Gymnasium task."""
    on_steps = frame["env"].map(lambda e: ENVS[e].measure == "steps").to_numpy()
    values = frame["steps"].astype(float)
    if not on_steps.all():
        values = values.where(on_steps, frame["measure"].astype(float))
    runs = values.groupby([frame[c] for c in RUN], sort=False)
    lower_envs = [name for name, spec in ENVS.items() if spec.lower_is_better]
    lower = frame["env"].isin(lower_envs).to_numpy()
    best = np.where(lower, runs.cummin(), runs.cummax())
    best = best.astype("int64") if on_steps.all() else best
    if "best" in frame.columns:
        wrong = ~np.isclose(frame["best"].to_numpy(dtype=float), best, rtol=0, atol=1e-9)
        if wrong.any():
            i = int(np.flatnonzero(wrong)[0])
            row = frame.iloc[i]
            raise ResultsError(
                f"{files[row['_file']]}: column 'best' disagrees with the best-so-far of 'steps' "
                f"for {_run_text(row)} at episode {row['episode']} (stored {row['best']}, "
                f"recomputed {best[i]}); the writer has a bug — drop the column or fix the writer"
            )
    frame["best"] = best
    return frame
