#!/usr/bin/env python3
"""Produce the OpenSim 4.6 JointReaction oracle for subject01 walking.

Provenance script, run once by hand (the project's build and tests never run Python):

    pip install opensim==4.6
    cd data/reference/opensim_jr && python3 make_jr_oracle.py [DATA_DIR]

DATA_DIR defaults to ../../../../shared/data/opensim/gait10dof18musc. Inputs: the model with
its reserve actuators, the trial's ExternalLoads and IK file (as the Static Optimization
oracle in ../opensim_so/), and that oracle's SO force file as JointReaction's `forces_file`.

Writes into this folder:

- jr_setup.xml: the AnalyzeTool setup that was run (paths relative to this folder): one
  JointReaction analysis per (on, in) choice, each for hip_r, knee_r and ankle_r;
- subject01_walk_JR_<on>_<in>_ReactionLoads.sto: OpenSim's own output for
  on child in child, on child in ground, on parent in ground and on parent in parent;
- jr_udot.csv: the accelerations OpenSim's forward dynamics gives at each frame with the SO
  forces applied (what JointReaction's realizeAcceleration computes), beside the reactions
  of the same state computed directly with Joint::calcReactionOnChildExpressedInGround, to
  confirm the AnalyzeTool output and to explain any remainder against recruit (which uses
  the kinematic accelerations of ../opensim_so/so_kinematics.csv).
"""
import csv
import os
import sys

import opensim as osim

HERE = os.path.dirname(os.path.abspath(__file__))
SO = os.path.join(HERE, "..", "opensim_so")
NAME = "subject01_walk_JR"
JOINTS = ["hip_r", "knee_r", "ankle_r"]
CHOICES = [("child", "child"), ("child", "ground"), ("parent", "ground"), ("parent", "parent")]


def rel(path):
    return os.path.relpath(os.path.abspath(path), HERE)


def frame_names(model, on_in):
    """express_in_frame takes frame names: the joint's child or parent body, or ground."""
    _, where = on_in
    names = []
    for j in JOINTS:
        joint = model.getJointSet().get(j)
        if where == "child":
            names.append(joint.getChildFrame().findBaseFrame().getName())
        elif where == "parent":
            names.append(joint.getParentFrame().findBaseFrame().getName())
        else:
            names.append("ground")
    return names


def write_setup(data, path):
    model = osim.Model(os.path.join(data, "subject01.osim"))
    tool = osim.AnalyzeTool()
    tool.setName(NAME)
    tool.setModelFilename(rel(os.path.join(data, "subject01.osim")))
    files = osim.ArrayStr()
    files.append(rel(os.path.join(data, "gait10dof_Reserve_Actuators.xml")))
    tool.setForceSetFiles(files)
    tool.setReplaceForceSet(False)
    tool.setResultsDir(".")
    tool.setOutputPrecision(16)
    tool.setInitialTime(0.0)
    tool.setFinalTime(2.5)
    tool.setSolveForEquilibrium(False)
    tool.setExternalLoadsFileName(rel(os.path.join(data, "subject01_walk_grf.xml")))
    tool.setCoordinatesFileName(rel(os.path.join(data, "subject01_walk_IK.mot")))
    tool.setLowpassCutoffFrequency(6.0)
    forces = rel(os.path.join(SO, "subject01_walk_SO_StaticOptimization_force.sto"))
    for on_in in CHOICES:
        jr = osim.JointReaction()
        jr.setName(f"{on_in[0]}_{on_in[1]}")
        jr.setStartTime(0.0)
        jr.setEndTime(2.5)
        jr.setStepInterval(1)
        jr.setInDegrees(False)
        jr.setForcesFileName(forces)
        names, on, inn = osim.ArrayStr(), osim.ArrayStr(), osim.ArrayStr()
        for j, f in zip(JOINTS, frame_names(model, on_in)):
            names.append(j)
            on.append(on_in[0])
            inn.append(f)
        jr.setJointNames(names)
        jr.setOnBody(on)
        jr.setInFrame(inn)
        tool.updAnalysisSet().cloneAndAppend(jr)
    tool.printToXML(path)


def read_rows(path, sep):
    lines = [l for l in open(path).read().split("\n") if l.strip() and not l.startswith("#")]
    if "endheader" in [l.strip() for l in lines]:
        lines = lines[[l.strip() for l in lines].index("endheader") + 1:]
    head = [h.strip() for h in lines[0].split(sep)]
    return head, [[float(v) for v in l.split(sep)] for l in lines[1:]]


def direct(data):
    """The same computation by hand, frame by frame: q, u from SO's states, the SO forces as
    overridden actuations, realizeAcceleration; record udot and the child-in-ground reactions."""
    model = osim.Model(os.path.join(data, "subject01.osim"))
    reserves = osim.ForceSet(os.path.join(data, "gait10dof_Reserve_Actuators.xml"))
    for i in range(reserves.getSize()):
        model.updForceSet().cloneAndAppend(reserves.get(i))
    loads = osim.ExternalLoads(os.path.join(data, "subject01_walk_grf.xml"), True)
    model.addModelComponent(loads)
    state = model.initSystem()
    kh, kin = read_rows(os.path.join(SO, "so_kinematics.csv"), ",")
    fh, frc = read_rows(os.path.join(SO, "subject01_walk_SO_StaticOptimization_force.sto"), "\t")
    coords = model.getCoordinateSet()
    cnames = [coords.get(i).getName() for i in range(coords.getSize())]
    acts = model.getActuators()
    rows = []
    for krow, frow in zip(kin, frc):
        assert abs(krow[0] - frow[0]) < 1e-9
        state.setTime(krow[0])
        for c in cnames:
            coords.get(c).setValue(state, krow[kh.index(c + "_q")], False)
        for c in cnames:
            coords.get(c).setSpeedValue(state, krow[kh.index(c + "_u")])
        for i in range(acts.getSize()):
            a = osim.ScalarActuator.safeDownCast(acts.get(i))
            a.overrideActuation(state, True)
            a.setOverrideActuation(state, frow[fh.index(a.getName())])
        model.realizeAcceleration(state)
        row = [krow[0]] + [coords.get(c).getAccelerationValue(state) for c in cnames]
        for j in JOINTS:
            r = model.getJointSet().get(j).calcReactionOnChildExpressedInGround(state)
            row += [r.get(1).get(k) for k in range(3)] + [r.get(0).get(k) for k in range(3)]
        rows.append(row)
    with open(os.path.join(HERE, "jr_udot.csv"), "w", newline="") as f:
        f.write("# OpenSim 4.6 forward-dynamics udot with the SO forces applied, and\n")
        f.write("# Joint::calcReactionOnChildExpressedInGround of that state (N, N m).\n")
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["time"] + [f"{c}_udot" for c in cnames]
                   + [f"{j}_{s}" for j in JOINTS for s in ("fx", "fy", "fz", "mx", "my", "mz")])
        for row in rows:
            w.writerow([repr(v) for v in row])


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    data = args[0] if args else os.path.join(
        HERE, "../../../../shared/data/opensim/gait10dof18musc")
    os.chdir(HERE)
    osim.Logger.setLevelString("warn")
    setup = os.path.join(HERE, "jr_setup.xml")
    write_setup(data, setup)
    if not osim.AnalyzeTool(setup).run():
        sys.exit("AnalyzeTool failed")
    direct(data)
    for leftover in ("opensim.log",):
        p = os.path.join(HERE, leftover)
        if os.path.exists(p):
            os.remove(p)
    print("OpenSim", osim.__version__, "python", sys.version.split()[0])


if __name__ == "__main__":
    main()
