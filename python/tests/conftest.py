"""Shared fixtures: the repository root, the OpenSim reference data beside it, and the CLI.

Tests that need the reference data (``../shared/data`` beside the repository) skip without it,
unless ``RECRUIT_REQUIRE_DATA=1`` (as ``.ci/run`` sets), when its absence is a failure.
"""

from __future__ import annotations

import csv
import math
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT.parent / "shared" / "data"
GAIT = DATA / "opensim" / "gait10dof18musc"
WALK = ROOT / "problems" / "gait10dof18musc-walk.toml"


def require_gait() -> None:
    if GAIT.is_dir():
        return
    if os.environ.get("RECRUIT_REQUIRE_DATA") == "1":
        pytest.fail(f"RECRUIT_REQUIRE_DATA=1 but {GAIT} does not exist: the OpenSim reference data must be beside the repository")
    pytest.skip(f"skipped: {GAIT} not found (OpenSim reference data; see README 'Reference data')")


@pytest.fixture(scope="session")
def cli() -> Path:
    """The release CLI (``cargo test --release`` or ``cargo build --release`` builds it)."""
    exe = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")) / "release" / "recruit"
    if not exe.is_file():
        subprocess.run(["cargo", "build", "--release", "--locked", "--bin", "recruit"], cwd=ROOT, check=True)
    return exe


def run_cli(cli: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([os.fspath(cli), *args], cwd=ROOT, capture_output=True, text=True)


def read_csv_exact(path: Path) -> tuple[list[str], list[list[float]]]:
    """A CSV table the CLI wrote: header and rows of floats parsed by Python's ``float``,
    which reads the writer's shortest round-trip text back to the same bits."""
    with open(path, newline="") as f:
        rows = [r for r in csv.reader(l for l in f if not l.startswith("#"))]
    return rows[0], [[float(x) for x in r] for r in rows[1:]]


def same_bits(a: float, b: float) -> bool:
    """Equal to the last bit (NaN equals NaN; -0.0 differs from 0.0)."""
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return a == b and math.copysign(1.0, a) == math.copysign(1.0, b)


def assert_frame_equals_csv(df, path: Path) -> None:
    header, rows = read_csv_exact(path)
    assert header[0] == "time"
    assert list(df.columns) == header[1:], f"{path.name}: columns differ"
    assert df.index.name == "time"
    assert len(df) == len(rows), f"{path.name}: {len(df)} rows, file has {len(rows)}"
    values = df.to_numpy()
    for i, row in enumerate(rows):
        assert same_bits(float(df.index[i]), row[0]), f"{path.name} row {i}: time"
        for j, v in enumerate(row[1:]):
            got = float(values[i, j])
            assert same_bits(got, v), f"{path.name} row {i} column {header[j + 1]}: {got!r} != {v!r}"
