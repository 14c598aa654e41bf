"""Model, motion, inverse dynamics and muscle paths on NumPy arrays."""

from __future__ import annotations

import numpy as np
import pytest

import recruit
from conftest import GAIT, ROOT, read_csv_exact, require_gait, run_cli, same_bits

SEED = ROOT / "data" / "models" / "seed.toml"


def test_model_names():
    m = recruit.Model.from_file(SEED)
    assert m.coordinates[:3] == ["pelvis_tilt", "pelvis_tx", "pelvis_ty"]
    assert len(m.muscles) == 18 and "soleus_r" in m.muscles
    assert m.bodies[0] == "ground"


def test_read_motion_is_the_file_indexed_by_time():
    require_gait()
    path = GAIT / "subject01_walk_IK.mot"
    df = recruit.read_motion(path)
    lines = path.read_text().splitlines()
    body = lines[[l.strip() for l in lines].index("endheader") + 1 :]
    header = body[0].split("\t")
    rows = [[float(x) for x in l.split("\t")] for l in body[1:] if l.strip()]
    assert df.index.name == "time" and list(df.columns) == [h.strip() for h in header[1:]]
    assert df.attrs["in_degrees"] is True
    assert len(df) == len(rows)
    v = df.to_numpy()
    assert all(same_bits(df.index[i], r[0]) and all(same_bits(v[i, j], x) for j, x in enumerate(r[1:])) for i, r in enumerate(rows))


def test_inverse_dynamics_equals_cli_id(cli, tmp_path):
    """No loads: the CLI's generalized forces from the kinematics it used, bit for bit."""
    require_gait()
    out = tmp_path / "id"
    p = run_cli(cli, "id", "--model", str(GAIT / "subject01.osim"), "--motion", str(GAIT / "subject01_walk_IK.mot"),
                "--lowpass", "6", "--filter", "opensim", "--no-plots", "--out", str(out))
    assert p.returncode == 0, p.stderr
    m = recruit.Model.from_file(GAIT / "subject01.osim")
    header, kin = read_csv_exact(out / "kinematics.csv")
    kin = np.array(kin)
    col = {h: k for k, h in enumerate(header)}
    q, u, a = (kin[:, [col[f"{c}_{s}"] for c in m.coordinates]] for s in ("q", "u", "udot"))
    tau = m.inverse_dynamics(q, u, a)
    gheader, g = read_csv_exact(out / "generalized_forces.csv")
    assert gheader[1:] == m.coordinates
    g = np.array(g)[:, 1:]
    assert tau.shape == g.shape
    assert np.array_equal(tau, g), np.abs(tau - g).max()
    # One state gives one row.
    assert np.array_equal(m.inverse_dynamics(q[7], u[7], a[7]), tau[7])


def test_inverse_dynamics_mass_matrix_symmetric_positive_and_loads_enter_as_jacobian_transpose():
    m = recruit.Model.from_file(SEED)
    n = len(m.coordinates)
    rng = np.random.default_rng(3)
    q = rng.uniform(-0.4, 0.4, n)
    q[1:3] = [0.1, 0.95]
    zero = np.zeros(n)
    bias = m.inverse_dynamics(q, zero, zero)
    M = np.stack([m.inverse_dynamics(q, zero, e) - bias for e in np.eye(n)], axis=1)
    assert np.abs(M - M.T).max() < 1e-12 * np.abs(M).max()
    assert np.linalg.eigvalsh(M).min() > 0
    # A pure vertical force F on the pelvis at a point p: tau changes by -J^T f; for the
    # pelvis translation coordinates (tx, ty: ground x, y) that is -F exactly.
    F = np.array([0.0, 500.0, 0.0])
    load = np.concatenate([F, [0.05, 0.9, 0.0], np.zeros(3)])
    loaded = m.inverse_dynamics(q, zero, zero, loads={m.bodies[1]: load})
    assert loaded[2] - bias[2] == pytest.approx(-500.0, rel=1e-12)
    assert loaded[1] - bias[1] == pytest.approx(0.0, abs=1e-9)


def test_moment_arms_are_minus_length_derivative():
    """r = -dL/dq from model.paths against central differences of its own lengths."""
    m = recruit.Model.from_file(SEED)
    n = len(m.coordinates)
    q = np.zeros(n)
    q[m.coordinates.index("hip_flexion_r")] = 0.3
    q[m.coordinates.index("knee_angle_r")] = -0.5
    lengths, arms = m.paths(q)
    assert lengths.shape == (len(m.muscles),) and arms.shape == (n, len(m.muscles))
    assert (lengths > 0).all()
    h = 1e-6
    for c in range(n):
        dq = np.zeros(n)
        dq[c] = h
        lp, _ = m.paths(q + dq)
        lm, _ = m.paths(q - dq)
        fd = -(lp - lm) / (2 * h)
        assert np.abs(fd - arms[c]).max() < 1e-7, m.coordinates[c]
    assert np.abs(arms).max() > 0.01
    # Frames stack.
    L2, R2 = m.paths(np.stack([q, q]))
    assert np.array_equal(L2[1], lengths) and np.array_equal(R2[0], arms)
