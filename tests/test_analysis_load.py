"""Loading the results store: accepted layouts, derived columns, and one-line errors."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from analysis.load import ResultsError, load_results, load_store
from tests.helpers.synthetic import run_frame, write_campaign, write_run


def acrobot_run(seed: int, agent: str = "nfac", n: int = 5) -> pd.DataFrame:
    return run_frame(agent, "acrobot", seed, [500, 400, 450, 300, 500][:n])


def test_run_directory_loads_with_contract_dtypes(tmp_path: Path) -> None:
    write_run(tmp_path / "run", pd.concat([acrobot_run(0), acrobot_run(1, "cacla")]))
    frame = load_results(tmp_path / "run")
    assert len(frame) == 10
    assert frame["seed"].dtype == np.int64 and frame["steps"].dtype == np.int64
    assert frame["goal"].dtype == bool and frame["diverged"].dtype == bool
    assert list(frame["label"].unique()) == ["cacla", "nfac"]  # label defaults to the agent
    assert frame[frame.agent == "nfac"]["best"].tolist() == [500, 400, 400, 300, 300]


def test_best_is_recomputed_running_max_on_cartpole_and_diverged_defaults(tmp_path: Path) -> None:
    run = run_frame("cacla", "cartpole", 0, [10, 30, 20, 500, 40]).drop(
        columns=["best", "diverged"]
    )
    write_run(tmp_path, run)
    frame = load_results(tmp_path)
    assert frame["best"].tolist() == [10, 30, 30, 500, 500]
    assert not frame["diverged"].any()


def test_campaign_globs_nested_runs_and_repeats(tmp_path: Path) -> None:
    write_campaign(tmp_path / "camp", [acrobot_run(0), acrobot_run(1)], {"config_hash": "x"})
    write_run(tmp_path / "multi" / "0", acrobot_run(2))
    write_run(tmp_path / "multi" / "1", acrobot_run(3))
    (tmp_path / "camp" / "chunks" / ".chunk-009.parquet").write_bytes(b"half written")
    store = load_store(
        [tmp_path / "camp", tmp_path / "camp" / "chunks" / "chunk-000.parquet", tmp_path / "multi"]
    )
    assert sorted(store.frame["seed"].unique()) == [0, 1, 2, 3]  # chunk-000 is read once
    assert len(store.files) == 4
    assert [m.data for m in store.manifests][0] == {"config_hash": "x"}
    globbed = load_results(str(tmp_path / "multi" / "*"))
    assert sorted(globbed["seed"].unique()) == [2, 3]


def test_label_and_variant_columns_make_distinct_curves(tmp_path: Path) -> None:
    a = acrobot_run(0).assign(variant="warm")
    b = acrobot_run(0).assign(variant="reinit")  # same seed, different config: not a duplicate
    write_run(tmp_path / "v", pd.concat([a, b]))
    assert sorted(load_results(tmp_path / "v")["label"].unique()) == [
        "nfac (reinit)",
        "nfac (warm)",
    ]
    write_run(tmp_path / "l", acrobot_run(0).assign(label="NFAC-big"))
    assert load_results(tmp_path / "l")["label"].unique().tolist() == ["NFAC-big"]


def test_tuning_directory_is_found(tmp_path: Path) -> None:
    write_run(tmp_path, acrobot_run(0))
    (tmp_path / "tuning" / "plots").mkdir(parents=True)
    (tmp_path / "tuning" / "tuning_summary.json").write_text(json.dumps({"best": 1}))
    (tmp_path / "tuning" / "plots" / "history.png").write_bytes(b"png")
    (tuning,) = load_store(tmp_path).tuning
    assert tuning.summary == {"best": 1}
    assert [p.name for p in tuning.plots] == ["history.png"]
    # A tuning directory without results may be passed beside the results.
    store = load_store([tmp_path / "tuning", tmp_path])
    assert len(store.tuning) == 1 and len(store.files) == 1  # found twice, shown once


def _one_line_error(paths: object) -> str:
    with pytest.raises(ResultsError) as info:
        load_store(paths)  # type: ignore[arg-type]
    message = str(info.value)
    assert "\n" not in message
    return message


def test_missing_column(tmp_path: Path) -> None:
    write_run(tmp_path, acrobot_run(0).drop(columns="steps"))
    message = _one_line_error(tmp_path)
    assert "results.parquet" in message and "'steps'" in message


def test_corrupt_parquet(tmp_path: Path) -> None:
    (tmp_path / "results.parquet").write_bytes(b"PAR1 this is not parquet")
    message = _one_line_error(tmp_path)
    assert str(tmp_path / "results.parquet") in message and "corrupt" in message


def test_empty_directory_and_missing_path(tmp_path: Path) -> None:
    assert "no results found" in _one_line_error(tmp_path)
    assert "no such file" in _one_line_error(tmp_path / "nope")
    assert "matches no" in _one_line_error(str(tmp_path / "*.parquet"))


def test_duplicate_rows_name_both_files(tmp_path: Path) -> None:
    write_run(tmp_path / "a", acrobot_run(0))
    write_run(tmp_path / "b", acrobot_run(0))
    message = _one_line_error([tmp_path / "a", tmp_path / "b"])
    assert "duplicate" in message and "seed=0" in message
    assert str(tmp_path / "a") in message and str(tmp_path / "b") in message


@pytest.mark.parametrize(
    ("change", "expected"),
    [
        (lambda f: f.assign(steps=f["steps"].astype(float)), "dtype float64"),
        (lambda f: f.assign(best=f["best"] + 1), "'best' disagrees"),
        (lambda f: f[f["episode"] != 3], "not every episode"),
        (lambda f: f.assign(env="pendulum"), "unknown env 'pendulum'"),
        (lambda f: f.assign(goal=f["goal"].where(f["episode"] != 2)), "missing values"),
        (lambda f: f.iloc[:0], "no rows"),
    ],
)
def test_bad_contents(tmp_path: Path, change, expected: str) -> None:
    write_run(tmp_path, change(acrobot_run(0)))
    message = _one_line_error(tmp_path)
    assert expected in message and "results.parquet" in message


def test_corrupt_manifest(tmp_path: Path) -> None:
    write_run(tmp_path, acrobot_run(0))
    (tmp_path / "manifest.json").write_text("{not json")
    assert "manifest.json: not valid JSON" in _one_line_error(tmp_path)
