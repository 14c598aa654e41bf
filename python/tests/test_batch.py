"""recruit.batch through executors: the serial run, a process pool and a Dask cluster give the
same summary; a broken row fails alone; a rerun skips what finished."""

from __future__ import annotations

import multiprocessing
from concurrent.futures import ProcessPoolExecutor

import pytest

import recruit
from recruit.batch import TIMING_COLUMNS
from conftest import ROOT

SETUPS = ["setup1", "setup3", "setup5"]
CRITERIA = ["quadratic", "linear"]


@pytest.fixture()
def manifest(tmp_path):
    rows = ["id,setup,recruitment.criterion"]
    for s in SETUPS:
        for c in CRITERIA:
            rows.append(f"{s}-{c},{ROOT / 'problems' / (s + '.toml')},{c}")
    rows.append(f"broken,{ROOT / 'problems' / 'setup5.toml'},cubic")
    path = tmp_path / "trials.csv"
    path.write_text("\n".join(rows) + "\n")
    return path


def compare(a, b):
    """Equal but for the wall-time columns."""
    return a.drop(columns=list(TIMING_COLUMNS)).equals(b.drop(columns=list(TIMING_COLUMNS)))


@pytest.fixture()
def serial(manifest, tmp_path):
    return recruit.batch(manifest, out=tmp_path / "serial")


def test_serial_batch_broken_row_fails_alone_and_rerun_skips(serial, manifest, tmp_path):
    s = serial.set_index("id")
    assert len(s) == len(SETUPS) * len(CRITERIA) + 1
    assert (s.drop(index="broken")["status"] == "ok").all()
    assert s.loc["broken", "status"] == "failed"
    assert "criterion" in s.loc["broken", "error"] and "cubic" in s.loc["broken", "error"]
    assert (s.drop(index="broken")["frames_solved"] > 0).all()
    on_disk = (tmp_path / "serial" / "batch_summary.csv").read_text()
    assert on_disk.splitlines()[0].startswith("id,status")
    again = recruit.batch(manifest, out=tmp_path / "serial").set_index("id")
    assert (again.drop(index="broken")["status"] == "skipped").all()
    assert again.loc["broken", "status"] == "failed"
    cols = ["frames_solved", "max_activity", "error"]
    assert again[cols].equals(s[cols])


def test_process_pool_gives_the_same_summary(serial, manifest, tmp_path):
    # spawn: a forked child would inherit the parent's initialised (but thread-less) rayon pool.
    with ProcessPoolExecutor(max_workers=2, mp_context=multiprocessing.get_context("spawn")) as ex:
        pooled = recruit.batch(manifest, out=tmp_path / "pool", executor=ex)
    assert compare(pooled, serial)


def test_dask_local_cluster_gives_the_same_summary(serial, manifest, tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            assert len(client.scheduler_info()["workers"]) == 2
            dasked = recruit.batch(manifest, out=tmp_path / "dask", executor=client.get_executor())
    assert compare(dasked, serial)
