"""Many trials: a manifest (CSV, one row per trial) run as ``recruit batch`` runs it, here or
through any executor.

The manifest has columns ``id`` and ``setup`` (relative to the manifest), then any setup key
in dotted form as an override (``recruitment.criterion``, ``window.side``, ``model.file``, …;
paths relative to the manifest). Each trial's outputs go to its own content-addressed
directory ``out/<id>-<hash>`` with a done-marker written last, so a rerun skips finished
trials and redoes unfinished ones; one failing trial does not stop the others. The work is
the library's (``recruit::batch``): this module only hands rows to workers.

``executor`` is anything with ``map`` or ``submit`` (``concurrent.futures`` pools, a Dask
``Client.get_executor()``, Ray's ``ray.util.multiprocessing.Pool``); each row is one task,
run in a worker by :func:`run_row` (``recruit`` must be importable there; with a
``ProcessPoolExecutor`` use the ``spawn`` or ``forkserver`` context: a forked child inherits
the parent's thread pool without its threads). Without an executor the batch runs here on
``jobs`` threads, exactly as ``recruit batch --jobs``.
"""

from __future__ import annotations

import io
import os
from pathlib import Path
from typing import Any, Optional, Union

import pandas as pd

from . import _recruit

#: Columns of ``batch_summary.csv``.
SUMMARY_COLUMNS: tuple[str, ...] = tuple(_recruit.SUMMARY_COLUMNS)
#: The columns that differ between two runs of the same batch (wall times).
TIMING_COLUMNS: tuple[str, ...] = tuple(c for c in SUMMARY_COLUMNS if c.startswith("time_"))
#: The summary file in ``out``.
SUMMARY_FILE: str = _recruit.SUMMARY_FILE
#: Written last into a trial's directory: its presence means the trial finished.
DONE_MARKER: str = _recruit.DONE_MARKER

PathLike = Union[str, "os.PathLike[str]"]


def read_summary(path: PathLike) -> pd.DataFrame:
    """Reads a ``batch_summary.csv`` (of ``recruit batch`` or :func:`batch`) as the DataFrame
    :func:`batch` returns."""
    return _summary(Path(path).read_text(encoding="utf-8"))


def _summary(text: str) -> pd.DataFrame:
    # Every cell as text, numbers through Python's float (exact for the writer's shortest
    # round-trip text, whatever pandas' own parser does); empty numeric cells are NaN.
    df = pd.read_csv(io.StringIO(text), dtype=str, keep_default_na=False)
    for c in df.columns:
        if c in ("frames_solved", "frames"):
            df[c] = df[c].astype(int)
        elif c == "max_activity" or c.startswith("time_"):
            df[c] = [float(v) if v != "" else float("nan") for v in df[c]]
    return df


def run_row(manifest: str, index: int, out: str) -> tuple:
    """Runs row ``index`` of ``manifest`` into the batch folder ``out`` (in a worker) and
    returns its outcome. A trial's own failure is its status, not an exception."""
    return _recruit.run_row(manifest, index, out)


def _map(executor: Any, fn: Any, *iterables: Any) -> list:
    if hasattr(executor, "map"):
        return list(executor.map(fn, *iterables))
    futures = [executor.submit(fn, *args) for args in zip(*iterables)]
    return [f.result() for f in futures]


def batch(
    manifest: PathLike,
    out: PathLike,
    executor: Any = None,
    *,
    jobs: Optional[int] = None,
    shard: Optional[str] = None,
) -> pd.DataFrame:
    """Runs the rows of ``manifest`` (all, or those of ``shard="K/N"``) into the batch folder
    ``out``, as ``recruit batch manifest --out out`` does, through ``executor`` (see the
    module docs) or here on ``jobs`` threads; rewrites ``out/batch_summary.csv`` from every
    trial directory in ``out`` and returns it as a DataFrame (sorted by id; ``status`` ``ok``,
    ``skipped``, ``unsolved`` or ``failed`` with its ``error``)."""
    manifest = os.fspath(Path(manifest).resolve())
    out = os.fspath(Path(out).resolve())
    if executor is None:
        text, _ = _recruit.run_batch(manifest, out, jobs, shard)
        return _summary(text)
    if jobs is not None:
        raise ValueError("jobs: give it to the executor (max_workers, n_workers), not to batch")
    rows = _recruit.batch_rows(manifest, out, shard)
    n = len(rows)
    outcomes = _map(executor, run_row, [manifest] * n, [i for i, _ in rows], [out] * n)
    return _summary(_recruit.finish_batch(out, [tuple(o) for o in outcomes]))


def merge(dirs: list[PathLike], out: Optional[PathLike] = None) -> pd.DataFrame:
    """``recruit batch --merge``: the summary of every trial directory in the batch folders
    ``dirs`` (written to ``out/batch_summary.csv`` when ``out`` is given)."""
    text = _recruit.merge_summaries(
        [os.fspath(d) for d in dirs], None if out is None else os.fspath(out)
    )
    return _summary(text)
