#!/usr/bin/env python3
"""Produce the OpenSim 4.6 Static Optimization oracle for the Rajagopal 2016 walk.

Provenance script, run once by hand (the project's build and tests never run Python):

    pip install opensim==4.6
    cd data/reference/opensim_so_rajagopal && python3 make_so_oracle.py [DATA_DIR] [--reuse] [--moment-arms-only] [--timing-only]

DATA_DIR defaults to ../../../../shared/data/opensim/rajagopal2016 (the shared data folder
beside the repository). Same recipe as ../opensim_so/make_so_oracle.py (Gait10dof18musc), for
`subject_scaled_walk.osim` with the pipeline's `cmc_actuators.xml` appended, `grf_walk.xml`,
`ik_output_walk.mot` at 6 Hz, IPOPT tolerance 1e-6, `use_muscle_physiology = false`, over a
short window (SO costs about 0.2 s per frame). Writes into this folder:

- so_setup.xml: the AnalyzeTool setup that was run (paths relative to this folder);
- rajagopal_walk_SO_StaticOptimization_activation.sto: OpenSim's own output (muscles: a;
  actuators: force / optimal_force);
- so_kinematics.csv: the q and u SO saw (its StatesReporter, after AnalyzeTool's per-frame
  assembly) and the target udot (d/dt of GCVSplineSet(5) of the speed column), rad, m;
- so_failed_frames.csv: frames where IPOPT reported failure;
- so_moment_arms.csv: OpenSim's own moment arms (MomentArmSolver, the generalized force per
  newton of tension that SO applies) of the 42 wrapping muscles about every coordinate SO
  balances (29: not locked, not coupled; the pelvis's and the other leg's included), at SO's frames (q of so_kinematics.csv), `<muscle>@<coordinate>`
  columns, pairs that are 0 at every frame left out (for the 38 other muscles OpenSim's moment
  arm equals -dL/dq to 9e-10 m: ../../../../shared/data/opensim/rajagopal2016/README.md);
- so_timing.csv: wall and CPU times of SO over the whole ID window 0.45-1.8 s (136 frames) and
  of the oracle window, with the load average (the 2-core machine is shared).
"""
import csv
import os
import sys
import time

import opensim as osim

HERE = os.path.dirname(os.path.abspath(__file__))
NAME = "rajagopal_walk_SO"
START, END = 0.45, 0.85


def rel(path):
    return os.path.relpath(os.path.abspath(path), HERE)


def write_setup(data, path, start=START, end=END, name=NAME, tolerance=1e-6,
                max_iterations=1000, precision=10, states=True):
    tool = osim.AnalyzeTool()
    tool.setName(name)
    tool.setModelFilename(rel(os.path.join(data, "subject_scaled_walk.osim")))
    files = osim.ArrayStr()
    files.append(rel(os.path.join(data, "cmc_actuators.xml")))
    tool.setForceSetFiles(files)
    tool.setReplaceForceSet(False)
    tool.setResultsDir(".")
    tool.setOutputPrecision(precision)
    tool.setInitialTime(start)
    tool.setFinalTime(end)
    tool.setSolveForEquilibrium(False)
    tool.setExternalLoadsFileName(rel(os.path.join(data, "grf_walk.xml")))
    tool.setCoordinatesFileName(rel(os.path.join(data, "ik_output_walk.mot")))
    tool.setLowpassCutoffFrequency(6.0)
    so = osim.StaticOptimization()
    so.setName("StaticOptimization")
    so.setStartTime(start)
    so.setEndTime(end)
    so.setStepInterval(1)
    so.setInDegrees(True)
    so.setUseModelForceSet(True)
    so.setActivationExponent(2.0)
    so.setUseMusclePhysiology(False)
    so.setConvergenceCriterion(tolerance)
    so.setMaxIterations(max_iterations)
    tool.updAnalysisSet().cloneAndAppend(so)
    if states:
        sr = osim.StatesReporter()
        sr.setName("StatesReporter")
        sr.setStartTime(start)
        sr.setEndTime(end)
        sr.setStepInterval(1)
        sr.setInDegrees(False)
        tool.updAnalysisSet().cloneAndAppend(sr)
    tool.printToXML(path)


def run_once(setup):
    tool = osim.AnalyzeTool(setup)
    t0, c0 = time.perf_counter(), time.process_time()
    ok = tool.run()
    dt, dc = time.perf_counter() - t0, time.process_time() - c0
    if not ok:
        sys.exit("AnalyzeTool failed")
    return dt, dc


def read_rows(path, sep):
    lines = [l for l in open(path).read().split("\n") if l.strip() and not l.startswith("#")]
    stripped = [l.strip() for l in lines]
    if "endheader" in stripped:
        lines = lines[stripped.index("endheader") + 1:]
    head = lines[0].split(sep)
    return head, [[float(v) for v in l.split(sep)] for l in lines[1:]]


def so_kinematics(setup, out_csv):
    """q, u from the StatesReporter (what SO saw), target udot as StaticOptimizationTarget
    computes it: the first derivative of GCVSplineSet(5) of the states storage's speed column
    at the frame time (see ../opensim_so/README.md)."""
    tool = osim.AnalyzeTool(setup)
    model = tool.getModel()
    state = model.initSystem()
    tool.loadStatesFromFile(state)
    store = tool.getStatesStorage()
    splines = osim.GCVSplineSet(5, store)
    labels = store.getColumnLabels()
    coords = model.getCoordinateSet()
    names = [coords.get(i).getName() for i in range(coords.getSize())]
    sh, sr = read_rows(os.path.join(HERE, f"{NAME}_StatesReporter_states.sto"), "\t")
    rows = []
    for rec in sr:
        t = rec[0]
        row = [t]
        for c in names:
            qc = coords.get(c)
            qn, un = (qc.getStateVariableNames().get(k) for k in (0, 1))
            ui = labels.findIndex(un) - 1
            assert ui >= 0, c
            ud = splines.get(ui).calcDerivative(osim.StdVectorInt([0]), osim.Vector(1, t))
            row += [rec[sh.index(qn)], rec[sh.index(un)], ud]
        rows.append(row)
    with open(out_csv, "w", newline="") as f:
        f.write("# q, u that OpenSim 4.6 Static Optimization saw (StatesReporter) and its target\n")
        f.write("# udot (d/dt of GCVSplineSet(5) of the speed column), lowpass 6 Hz. rad, m, s.\n")
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["time"] + [f"{c}_{s}" for c in names for s in ("q", "u", "udot")])
        for row in rows:
            w.writerow([f"{v:.12g}" for v in row])
    return len(rows)


def moment_arms(data, out_csv):
    model = osim.Model(os.path.join(data, "subject_scaled_walk.osim"))
    state = model.initSystem()
    kh, kin = read_rows(os.path.join(HERE, "so_kinematics.csv"), ",")
    coords = model.getCoordinateSet()
    names = [coords.get(i).getName() for i in range(coords.getSize())]
    # Every coordinate SO balances (not locked, not coupled): a wrapping path's generalized
    # forces are not only about the joints it crosses. OpenSim applies the tension at the
    # path's points, and where the tangent points of two wraps do not meet (the gastrocnemii)
    # those forces do not cancel: they reach the pelvis and the other leg's hip (about 0.2 mm
    # per newton), which SO uses against its costly residuals.
    balanced = [c for c in names
                if not coords.get(c).getLocked(state) and not coords.get(c).isConstrained(state)]
    pairs = []
    muscles = model.getMuscles()
    for i in range(muscles.getSize()):
        mus = muscles.get(i)
        gp = osim.GeometryPath.safeDownCast(mus.getPath())
        if gp.getWrapSet().getSize() == 0:
            continue
        pairs += [(mus.getName(), c) for c in balanced]
    values = []
    for row in kin:
        for c in names:
            coords.get(c).setValue(state, row[kh.index(f"{c}_q")], False)
        model.realizePosition(state)
        values.append([muscles.get(m).computeMomentArm(state, coords.get(c)) for m, c in pairs])
    # pairs that are round-off (below 1e-12 m) at every frame are left out
    keep = [j for j in range(len(pairs)) if any(abs(v[j]) > 1e-12 for v in values)]
    with open(out_csv, "w", newline="") as f:
        f.write("# OpenSim 4.6 MomentArmSolver moment arms (m) of the wrapping muscles at SO's q\n")
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["time"] + [f"{pairs[j][0]}@{pairs[j][1]}" for j in keep])
        for row, v in zip(kin, values):
            w.writerow([f"{row[0]:.12g}"] + [f"{v[j]:.10g}" for j in keep])
    return len(keep)


def timing(data, so_frames, so_wall, so_cpu):
    rows = [("cpu_count", os.cpu_count()), ("loadavg_1min_before", os.getloadavg()[0])]
    if so_wall == so_wall:
        rows += [(f"tool_run_{so_frames}_frames_wall", so_wall),
                 (f"tool_run_{so_frames}_frames_cpu", so_cpu)]
    full = os.path.join(HERE, "so_setup_full.xml")
    write_setup(data, full, start=0.45, end=1.8, name="rajagopal_walk_SO_full", states=False)
    wall, cpu = run_once(full)
    rows += [("tool_run_136_frames_wall", wall), ("tool_run_136_frames_cpu", cpu),
             ("loadavg_1min_after", os.getloadavg()[0])]
    os.remove(full)
    for f in os.listdir(HERE):
        if f.startswith("rajagopal_walk_SO_full"):
            os.remove(os.path.join(HERE, f))
    with open(os.path.join(HERE, "so_timing.csv"), "w") as f:
        f.write(f"# measured {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, "
                f"OpenSim {osim.__version__}, python {sys.version.split()[0]}\n")
        f.write("what,value\n")
        for k, v in rows:
            f.write(f"{k},{v:.4f}\n" if isinstance(v, float) else f"{k},{v}\n")
    print(rows)


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    data = args[0] if args else os.path.join(
        HERE, "../../../../shared/data/opensim/rajagopal2016")
    os.chdir(HERE)
    if "--moment-arms-only" in sys.argv[1:]:
        print(moment_arms(data, os.path.join(HERE, "so_moment_arms.csv")), "pairs")
        return
    if "--timing-only" in sys.argv[1:]:
        # Only so_timing.csv, the 136-frame run (to re-measure on an idle machine).
        osim.Logger.setLevelString("warn")
        timing(data, 0, float("nan"), float("nan"))
        return
    setup = os.path.join(HERE, "so_setup.xml")
    write_setup(data, setup)
    osim.Logger.setLevelString("info")
    log = os.path.join(HERE, "opensim.log")  # OpenSim's default file sink, in the cwd
    if "--reuse" in sys.argv[1:] and os.path.exists(log):
        # The SO run is already on disk (its log and outputs): only the rest is redone.
        wall = cpu = float("nan")
    else:
        wall, cpu = run_once(setup)
    failed = [line.split("time = ")[1].rstrip(".\n") for line in open(log)
              if "could not find a solution at time" in line]
    with open(os.path.join(HERE, "so_failed_frames.csv"), "w") as f:
        f.write("# frames where IPOPT reported failure (tolerance 1e-6)\ntime\n")
        for t in failed:
            f.write(f"{t}\n")
    n = so_kinematics(setup, os.path.join(HERE, "so_kinematics.csv"))
    print(n, "frames,", len(failed), "failed; wall", wall, "cpu", cpu)
    print(moment_arms(data, os.path.join(HERE, "so_moment_arms.csv")), "moment-arm pairs")
    osim.Logger.setLevelString("warn")
    timing(data, n, wall, cpu)
    for leftover in (f"{NAME}_StaticOptimization_controls.xml",
                     f"{NAME}_StaticOptimization_force.sto",
                     f"{NAME}_StatesReporter_states.sto", "opensim.log", "so_setup_full.xml"):
        p = os.path.join(HERE, leftover)
        if os.path.exists(p):
            os.remove(p)


if __name__ == "__main__":
    main()
