"""recruit.solve gives the numbers `recruit solve` writes, to the last bit."""

from __future__ import annotations

import json

import pytest

import recruit
from conftest import WALK, assert_frame_equals_csv, require_gait, run_cli

# summary.json keys that are wall times (differ between any two runs).
TIMING = {"time_total_s", "time_geometry_s", "time_recruitment_s", "time_reactions_s", "recruitment_us_per_frame"}


@pytest.fixture(scope="module")
def walk(cli, tmp_path_factory):
    """The CLI's run of the Gait10dof18musc walk and the Python one of the same setup."""
    require_gait()
    out = tmp_path_factory.mktemp("cli") / "walk"
    p = run_cli(cli, "solve", str(WALK), "--out", str(out), "--no-plots")
    assert p.returncode == 0, p.stderr
    return out, recruit.solve(str(WALK))


@pytest.mark.parametrize("table", recruit.TABLES[:-1])
def test_tables_equal_cli_files(walk, table):
    out, result = walk
    assert_frame_equals_csv(getattr(result, table), out / f"{table}.csv")


def test_recruitment_diagnostics_equal_cli_file_except_solve_time(walk):
    out, result = walk
    df = result.recruitment.drop(columns="solve_time_us")
    from conftest import read_csv_exact

    header, rows = read_csv_exact(out / "recruitment.csv")
    k = header.index("solve_time_us")
    trimmed = out / "recruitment_no_time.csv"
    with open(trimmed, "w") as f:
        f.write(",".join(h for i, h in enumerate(header) if i != k) + "\n")
        for r in rows:
            f.write(",".join(repr(v) for i, v in enumerate(r) if i != k) + "\n")
    assert_frame_equals_csv(df, trimmed)


def test_summary_equals_cli_summary_but_timing(walk):
    out, result = walk
    cli = json.loads((out / "summary.json").read_text())
    py = result.summary
    assert set(cli) == set(py)
    for k in set(cli) - TIMING:
        assert py[k] == cli[k], k
    assert py["frames_solved"] == 151 and py["frames_failed"] == 0


def test_overrides_equal_cli_options(cli, tmp_path):
    """criterion/samples as --criterion/--samples; dotted keys as --set; shortcuts as the
    options they are named after."""
    require_gait()
    out = tmp_path / "linear"
    p = run_cli(cli, "solve", str(WALK), "--criterion", "linear", "--samples", "40", "--out", str(out), "--no-plots")
    assert p.returncode == 0, p.stderr
    r = recruit.solve(WALK, criterion="linear", samples=40)
    assert r.summary["criterion"] == "linear" and r.summary["samples"] == 40
    assert_frame_equals_csv(r.muscle_forces, out / "muscle_forces.csv")
    r2 = recruit.solve(WALK, **{"recruitment.criterion": "linear", "window.samples": 40})
    assert r2.muscle_forces.equals(r.muscle_forces)
    r3 = recruit.solve(WALK, recruitment__criterion="linear", window__samples=40)
    assert r3.muscle_forces.equals(r.muscle_forces)
    out = tmp_path / "window"
    p = run_cli(cli, "solve", str(WALK), "--window", "0.6:1.0", "--set", "recruitment.criterion=linear", "--out", str(out), "--no-plots")
    assert p.returncode == 0, p.stderr
    r4 = recruit.solve(WALK, window=(0.6, 1.0), **{"recruitment.criterion": "linear"})
    assert_frame_equals_csv(r4.activities, out / "activities.csv")
    assert_frame_equals_csv(r4.reactions, out / "reactions.csv")


def test_override_error_is_the_cli_message(cli, tmp_path):
    require_gait()
    for key, value in [("recruitment.criterion", "cubic"), ("window.samples", "1"), ("recruitment.upper_bond", "true")]:
        with pytest.raises(recruit.RecruitError) as e:
            recruit.solve(WALK, **{key: value})
        msg = str(e.value)
        assert key in msg and value in msg, msg
        p = run_cli(cli, "solve", str(WALK), "--set", f"{key}={value}", "--out", str(tmp_path / "o"))
        assert p.returncode == 2
        line = [l for l in p.stderr.splitlines() if l.startswith("error: ")][0]
        assert msg == line[len("error: "):].replace("--set", recruit._recruit.OVERRIDE_ORIGIN), (msg, line)


def test_write_gives_the_cli_files(walk, tmp_path):
    out, result = walk
    files = result.write(tmp_path / "py", plots=False)
    assert any(f.endswith("muscle_forces.csv") for f in files)
    for name in ("muscle_forces.csv", "activities.csv", "reactions.csv", "generalized_forces.csv", "actuators.csv"):
        assert (tmp_path / "py" / name).read_bytes() == (out / name).read_bytes(), name
