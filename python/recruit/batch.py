"""Many trials: a manifest (CSV, one row per trial) run through any executor.

The manifest has columns ``id`` and ``setup`` (relative to the manifest), then any setup key
in dotted form as an override (``recruitment.criterion``, ``window.samples``, …). Each trial's
outputs go to ``out/<id>``; a trial whose folder holds the done-marker is skipped, so a rerun
redoes only what did not finish. One failing trial does not stop the others: its row in the
summary says ``failed`` with the error.

``executor`` is anything with ``map`` or ``submit`` (``concurrent.futures`` pools, a Dask
``Client.get_executor()``, Ray's ``ray.util.multiprocessing.Pool``); each trial is one task
that runs in the worker (``recruit`` must be importable there). Without one the trials run
here, one after the other, each using every core.
"""

from __future__ import annotations

import csv
import os
import time
from pathlib import Path
from typing import Any, Iterable, Optional, Union

import pandas as pd

#: Columns of ``batch_summary.csv``.
SUMMARY_COLUMNS = (
    "id",
    "status",
    "frames_solved",
    "frames_failed",
    "max_activity",
    "time_s",
    "error",
)
#: The columns that differ between two runs of the same batch (wall times).
TIMING_COLUMNS = ("time_s",)
#: Written last into a trial's folder: its presence means the trial finished.
DONE_MARKER = ".recruit-done"

# Override keys whose values are file paths, relative to the manifest.
_PATH_KEYS = ("model.file", "motion.file", "loads.grf", "loads.external_loads")

PathLike = Union[str, "os.PathLike[str]"]


def read_manifest(manifest: PathLike) -> list[dict[str, Any]]:
    """The manifest's rows as tasks: ``id``, ``setup`` (absolute) and ``overrides`` (dotted
    key → text, file paths made absolute)."""
    path = Path(manifest)
    base = path.resolve().parent
    with open(path, newline="", encoding="utf-8") as f:
        lines = [l for l in f if l.strip() and not l.lstrip().startswith("#")]
    reader = csv.DictReader(lines)
    fields = reader.fieldnames or []
    for need in ("id", "setup"):
        if need not in fields:
            raise ValueError(f"{path}: no '{need}' column (columns: {', '.join(fields)})")
    rows = []
    seen = set()
    for k, rec in enumerate(reader):
        tid = (rec.get("id") or "").strip()
        if not tid or tid in seen or "/" in tid or "\\" in tid or tid in (".", ".."):
            raise ValueError(
                f"{path}: row {k + 1}: id '{tid}' is empty, repeated or not a folder name"
            )
        seen.add(tid)
        overrides = []
        for key in fields:
            if key in ("id", "setup"):
                continue
            value = (rec.get(key) or "").strip()
            if value == "":
                continue
            if key in _PATH_KEYS:
                value = os.fspath(base / value)
            overrides.append((key, value))
        rows.append(
            {
                "id": tid,
                "setup": os.fspath(base / rec["setup"].strip()),
                "overrides": overrides,
            }
        )
    return rows


def run_trial(task: dict[str, Any]) -> dict[str, Any]:
    """Runs one manifest row into ``task["out"]/<id>`` and returns its summary row. Never
    raises for a trial's own failure (that is the row's ``failed`` status)."""
    from . import RecruitError, _recruit

    out = Path(task["out"]) / task["id"]
    row: dict[str, Any] = {c: None for c in SUMMARY_COLUMNS}
    row["id"] = task["id"]
    if (out / DONE_MARKER).is_file():
        prev = _read_done(out / DONE_MARKER)
        prev.update(id=task["id"], status="skipped", time_s=0.0)
        return prev
    start = time.perf_counter()
    try:
        result = _recruit.solve(task["setup"], list(map(tuple, task["overrides"])))
        result.write(os.fspath(out), task.get("plots", False), None)
        import json

        s = json.loads(result.summary_json())
        row.update(
            status="ok" if s["frames_solved"] > 0 else "unsolved",
            frames_solved=s["frames_solved"],
            frames_failed=s["frames_failed"],
            max_activity=max(
                (m["peak_activity"] for m in s["muscles"]), default=float("nan")
            ),
            error="",
        )
        row["time_s"] = time.perf_counter() - start
        _write_done(out / DONE_MARKER, row)
    except (RecruitError, OSError, ValueError) as e:
        row.update(status="failed", error=str(e), time_s=time.perf_counter() - start)
    return row


def _write_done(path: Path, row: dict[str, Any]) -> None:
    tmp = path.with_suffix(".tmp")
    with open(tmp, "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=SUMMARY_COLUMNS)
        w.writeheader()
        w.writerow(row)
    os.replace(tmp, path)


def _read_done(path: Path) -> dict[str, Any]:
    with open(path, newline="", encoding="utf-8") as f:
        rec = next(csv.DictReader(f))
    for k in ("frames_solved", "frames_failed"):
        rec[k] = int(rec[k])
    rec["max_activity"] = float(rec["max_activity"])
    return dict(rec)


def _run_all(executor: Any, tasks: list[dict[str, Any]]) -> Iterable[dict[str, Any]]:
    if executor is None:
        return [run_trial(t) for t in tasks]
    if hasattr(executor, "map"):
        return list(executor.map(run_trial, tasks))
    futures = [executor.submit(run_trial, t) for t in tasks]
    return [f.result() for f in futures]


def batch(
    manifest: PathLike,
    out: Optional[PathLike] = None,
    executor: Any = None,
    *,
    plots: bool = False,
) -> pd.DataFrame:
    """Runs every row of ``manifest`` (see the module docs) into ``out`` (default
    ``out/<manifest stem>`` beside the manifest) through ``executor``, writes
    ``out/batch_summary.csv`` and returns it as a DataFrame (one row per trial, manifest
    order)."""
    manifest = Path(manifest)
    out = Path(out) if out is not None else manifest.resolve().parent / "out" / manifest.stem
    out.mkdir(parents=True, exist_ok=True)
    tasks = read_manifest(manifest)
    for t in tasks:
        t["out"] = os.fspath(out.resolve())
        t["plots"] = plots
    rows = list(_run_all(executor, tasks))
    summary = pd.DataFrame(rows, columns=list(SUMMARY_COLUMNS))
    summary.to_csv(out / "batch_summary.csv", index=False)
    return summary
