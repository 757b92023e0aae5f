"""How values read in the report: numbers and p-values in table cells, runs of integers, nested
JSON as key-value rows, paths relative to the report."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

MISSING = "—"  # what a table shows for a missing value, in HTML and Markdown alike


def is_missing(value: Any) -> bool:
    """None or NaN (pandas gives NaN for an empty cell)."""
    return value is None or (isinstance(value, float) and np.isnan(value))


def fmt(value: Any, spec: str = "g") -> str:
    """A number for a table: '—' for missing, integers without a decimal point."""
    return MISSING if is_missing(value) else format(value, spec)


def fmt_interval(lo: float, hi: float) -> str:
    """A confidence interval of whole-number data (steps) at the data's resolution: ``[407,
    500]``, rounded outwards so that rounding never narrows it (a percentile bootstrap's bounds
    interpolate between order statistics: 407.925 says no more than 407)."""
    if is_missing(lo) or is_missing(hi):
        return f"[{MISSING}, {MISSING}]"
    return f"[{math.floor(lo + 1e-9):d}, {math.ceil(hi - 1e-9):d}]"


def fmt_score(*values: float) -> list[str]:
    """Scores with the fewest significant digits (3 at least) that tell them apart:
    ``39.8 vs 38.8``, ``312.4 vs 312.1``."""
    for digits in range(3, 10):
        texts = [format(v, f".{digits}g") for v in values]
        if len(set(texts)) == len(set(values)):
            return texts
    return [format(v, "g") for v in values]


def fmt_p(p: float) -> str:
    return fmt(p, ".3g") if np.isnan(p) or p >= 1e-4 else "<1e-4"


def compress_ints(values: list[int]) -> str:
    """[0, 1, 2, 3, 7, 9, 10] -> '0-3, 7, 9-10' (seeds lists are long)."""
    parts, i = [], 0
    while i < len(values):
        j = i
        while j + 1 < len(values) and values[j + 1] == values[j] + 1:
            j += 1
        parts.append(str(values[i]) if i == j else f"{values[i]}-{values[j]}")
        i = j + 1
    return ", ".join(parts)


def key_values(data: dict[str, Any]) -> pd.DataFrame:
    """A nested JSON object as a two-column table of dotted keys and values."""

    def walk(obj: dict[str, Any], prefix: str) -> list[tuple[str, str]]:
        rows = []
        for key, value in obj.items():
            name = f"{prefix}.{key}" if prefix else str(key)
            if isinstance(value, dict) and value:
                rows.extend(walk(value, name))
            elif isinstance(value, str):
                rows.append((name, value))
            elif (
                isinstance(value, list)
                and len(value) > 3
                and all(isinstance(v, int) and not isinstance(v, bool) for v in value)
            ):
                rows.append((name, f"{compress_ints(sorted(value))} ({len(value)} values)"))
            else:
                rows.append((name, json.dumps(value)))
        return rows

    return pd.DataFrame(walk(data, ""), columns=["key", "value"])


def relative(path: Path, out_dir: Path) -> str:
    """A path as seen from the report, so that the report can move with its results."""
    return Path(os.path.relpath(Path(path).resolve(), Path(out_dir).resolve())).as_posix()
