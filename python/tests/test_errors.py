"""Errors are Python exceptions with the command line's message, naming the file and key."""

from __future__ import annotations

import pytest

import recruit
from conftest import ROOT, WALK, require_gait, run_cli


def cli_message(cli, *args: str) -> str:
    p = run_cli(cli, *args)
    assert p.returncode != 0
    line = [l for l in p.stderr.splitlines() if l.startswith("error: ")][0]
    return line[len("error: "):]


def test_bad_setup_value_names_file_and_key(cli, tmp_path):
    require_gait()
    # The walk setup with its inputs made absolute and an unknown criterion.
    text = WALK.read_text().replace("../../shared", str(ROOT.parent / "shared"))
    assert 'criterion = "quadratic"' in text
    bad = tmp_path / "bad_walk.toml"
    bad.write_text(text.replace('criterion = "quadratic"', 'criterion = "cubic"'))
    with pytest.raises(recruit.RecruitError) as e:
        recruit.solve(bad)
    msg = str(e.value)
    assert str(bad) in msg and "[recruitment] criterion" in msg and "cubic" in msg, msg
    assert msg == cli_message(cli, "solve", str(bad), "--out", str(tmp_path / "o"))


def test_unknown_key_names_file_and_key(cli, tmp_path):
    bad = tmp_path / "unknown.toml"
    bad.write_text('[recruitment]\ncriterion = "linear"\nupper_bond = true\n')
    with pytest.raises(recruit.RecruitError) as e:
        recruit.solve(bad)
    msg = str(e.value)
    assert "unknown.toml" in msg and "upper_bond" in msg, msg
    assert msg == cli_message(cli, "solve", str(bad), "--out", str(tmp_path / "o"))


def test_bad_override_names_file_and_key():
    with pytest.raises(recruit.RecruitError) as e:
        recruit.solve(ROOT / "problems" / "setup5.toml", criterion="cubic")
    assert "setup5.toml" in str(e.value) and "criterion" in str(e.value)


def test_missing_model_file(tmp_path):
    with pytest.raises(recruit.RecruitError) as e:
        recruit.Model.from_file(tmp_path / "none.osim")
    assert "none.osim" in str(e.value)


def test_wrong_state_shape_is_value_error():
    m = recruit.Model.from_file(ROOT / "data" / "models" / "seed.toml")
    with pytest.raises(ValueError, match="expected"):
        m.inverse_dynamics([0.0], [0.0], [0.0])
