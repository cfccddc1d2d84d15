"""Estimate series exported as a table: CSV always, Parquet where pyarrow is
installed (an optional import: radsim does not depend on it).

One row per estimate: seed (-1 for a recording), radar, estimator, t_us
(mission clock), t_s (from the mission start), the three values in SI units
and the sample count behind the estimate.
"""

from __future__ import annotations

import csv
import importlib
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

from .protocol import KINDS
from .runs import EvaluationError, Series

__all__ = ["ESTIMATE_COLUMNS", "estimate_rows", "write_estimates"]

ESTIMATE_COLUMNS = ("seed", "radar", "estimator", "t_us", "t_s", "bias_range_m",
                    "bias_azimuth_rad", "bias_elevation_rad", "samples")


def estimate_rows(series: Mapping[int, Mapping[str, Series]], start_us: int,
                  seed: int = -1) -> Iterable[tuple[Any, ...]]:
    """The rows of one run's series, by radar, then estimator (KINDS order), then time."""
    for rid in sorted(series):
        by_kind = series[rid]
        for kind in [k for k in KINDS if k in by_kind] + sorted(set(by_kind) - set(KINDS)):
            s = by_kind[kind]
            for i in range(s.t_us.size):
                t = int(s.t_us[i])
                yield (seed, rid, kind, t, (t - start_us) * 1e-6, float(s.x[i, 0]),
                       float(s.x[i, 1]), float(s.x[i, 2]), int(s.count[i]))


def write_estimates(path: Path, rows: Iterable[tuple[Any, ...]]) -> int:
    """Write rows (ESTIMATE_COLUMNS) as CSV, or Parquet for a .parquet path;
    returns the number of rows. Raises EvaluationError for Parquet without
    pyarrow."""
    rows = list(rows)
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix.lower() == ".parquet":
        try:  # optional: imported by name so that radsim type-checks without it
            pa: Any = importlib.import_module("pyarrow")
            pq: Any = importlib.import_module("pyarrow.parquet")
        except ImportError:
            raise EvaluationError(f"{path}: Parquet needs pyarrow (pip install pyarrow); "
                                  f"or write a .csv") from None
        cols: list[Sequence[Any]] = (list(zip(*rows)) if rows
                                     else [() for _ in ESTIMATE_COLUMNS])
        types = [pa.int64(), pa.int64(), pa.string(), pa.int64(), pa.float64(), pa.float64(),
                 pa.float64(), pa.float64(), pa.int64()]
        table = pa.table({name: pa.array(list(c), type=t)
                          for name, c, t in zip(ESTIMATE_COLUMNS, cols, types)})
        pq.write_table(table, str(path))
        return len(rows)
    with open(path, "w", encoding="ascii", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(ESTIMATE_COLUMNS)
        for r in rows:
            w.writerow([repr(v) if isinstance(v, float) else v for v in r])
    return len(rows)
