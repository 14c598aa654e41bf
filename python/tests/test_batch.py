"""recruit.batch: the CLI's `recruit batch`, its own threads, a process pool and a Dask cluster
give the same summary (wall times aside); a broken row fails alone; a rerun skips; shards
merge into the whole."""

from __future__ import annotations

import multiprocessing
from concurrent.futures import ProcessPoolExecutor

import pandas as pd
import pytest

import recruit
from recruit.batching import SUMMARY_FILE, TIMING_COLUMNS
from conftest import ROOT, run_cli

SETUPS = ["setup1", "setup3", "setup5"]
CRITERIA = ["quadratic", "linear"]


@pytest.fixture(scope="module")
def manifest(tmp_path_factory):
    rows = ["id,setup,recruitment.criterion"]
    for s in SETUPS:
        for c in CRITERIA:
            rows.append(f"{s}-{c},{ROOT / 'problems' / (s + '.toml')},{c}")
    rows.append(f"broken,{ROOT / 'problems' / 'setup5.toml'},cubic")
    path = tmp_path_factory.mktemp("manifest") / "trials.csv"
    path.write_text("\n".join(rows) + "\n")
    return path


def untimed(df: pd.DataFrame) -> pd.DataFrame:
    return df.drop(columns=list(TIMING_COLUMNS)).reset_index(drop=True)


@pytest.fixture(scope="module")
def threads(manifest, tmp_path_factory):
    out = tmp_path_factory.mktemp("threads") / "batch"
    return out, recruit.batch(manifest, out, jobs=2)


def test_summary_equals_cli_batch(threads, manifest, cli, tmp_path):
    out, summary = threads
    p = run_cli(cli, "batch", str(manifest), "--out", str(tmp_path / "cli"), "--jobs", "2")
    assert p.returncode == 1, p.stderr  # the broken row
    from_cli = recruit.read_batch_summary(tmp_path / "cli" / SUMMARY_FILE)
    pd.testing.assert_frame_equal(untimed(summary), untimed(from_cli))
    # The same trial directories, with the same files (timing.json aside).
    for d in summary["dir"]:
        ours = sorted(f.name for f in (out / d).iterdir())
        theirs = sorted(f.name for f in (tmp_path / "cli" / d).iterdir())
        assert ours == theirs, d
        for name in ours:
            if name != "timing.json" and (out / d / name).is_file():
                assert (out / d / name).read_bytes() == (tmp_path / "cli" / d / name).read_bytes(), f"{d}/{name}"


def test_broken_row_fails_alone_and_rerun_skips(threads, manifest):
    out, summary = threads
    s = summary.set_index("id")
    assert len(s) == len(SETUPS) * len(CRITERIA) + 1
    assert (s.drop(index="broken")["status"] == "ok").all()
    assert (s.drop(index="broken")["frames_solved"] > 0).all()
    assert s.loc["broken", "status"] == "failed"
    assert "recruitment.criterion" in s.loc["broken", "error"] and "cubic" in s.loc["broken", "error"]
    again = recruit.batch(manifest, out, jobs=2).set_index("id")
    assert (again.drop(index="broken")["status"] == "skipped").all()
    assert again.loc["broken", "status"] == "failed"
    pd.testing.assert_frame_equal(again.drop(columns=["status", *TIMING_COLUMNS]), s.drop(columns=["status", *TIMING_COLUMNS]))


def test_process_pool_gives_the_same_summary(threads, manifest, tmp_path):
    _, summary = threads
    # spawn: a forked child would inherit the parent's thread pool without its threads.
    with ProcessPoolExecutor(max_workers=2, mp_context=multiprocessing.get_context("spawn")) as ex:
        pooled = recruit.batch(manifest, tmp_path / "pool", executor=ex)
    pd.testing.assert_frame_equal(untimed(pooled), untimed(summary))


def test_dask_local_cluster_gives_the_same_summary(threads, manifest, tmp_path):
    _, summary = threads
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            assert len(client.scheduler_info()["workers"]) == 2
            dasked = recruit.batch(manifest, tmp_path / "dask", executor=client.get_executor())
    pd.testing.assert_frame_equal(untimed(dasked), untimed(summary))


def test_shards_into_one_folder_and_merge_equal_the_whole(threads, manifest, tmp_path):
    _, summary = threads
    first = recruit.batch(manifest, tmp_path / "shared", shard="0/2")
    assert len(first) == 4  # rows 0, 2, 4, 6
    both = recruit.batch(manifest, tmp_path / "shared", shard="1/2")
    pd.testing.assert_frame_equal(untimed(both), untimed(summary))
    recruit.batch(manifest, tmp_path / "a", shard="0/2")
    recruit.batch(manifest, tmp_path / "b", shard="1/2")
    merged = recruit.batch_merge([tmp_path / "a", tmp_path / "b"], tmp_path / "merged")
    pd.testing.assert_frame_equal(untimed(merged), untimed(summary))
    assert (tmp_path / "merged" / SUMMARY_FILE).is_file()


def test_bad_shard_and_manifest_raise(manifest, tmp_path):
    with pytest.raises(recruit.RecruitError, match="shard"):
        recruit.batch(manifest, tmp_path / "x", shard="2/2")
    bad = tmp_path / "bad.csv"
    bad.write_text("name,setup\nx,setup1.toml\n")
    with pytest.raises(recruit.RecruitError, match="bad.csv"):
        recruit.batch(bad, tmp_path / "y")
