#!/usr/bin/env python3
"""OpenSim 4.6 oracle of muscle strength as Static Optimization computes it with
`use_muscle_physiology = true`: each muscle's `calcInextensibleTendonActiveFiberForce(s, 1)`
(rigid tendon, no passive force), and the curves it is made of.

Provenance script, run once by hand (the project's build and tests never run Python):

    pip install opensim==4.6
    cd data/reference/opensim_strength && python3 make_strength_oracle.py

Writes into this folder:

- strength_muscles.osim: a one-slider model (a body on a SliderJoint along ground x, coordinate
  `x`) with eight muscles of the three classes, each a straight path from the ground origin to
  the body origin (so the path length is x and its lengthening speed is the coordinate speed),
  with default and non-default curve parameters, pennation, damping and tendon settings;
- strength.csv: `muscle,length,speed,strength` with OpenSim's
  calcInextensibleTendonActiveFiberForce(state, 1.0) at a grid of (x, xdot), N;
- curves.csv: `muscle,curve,x,value`: Millard's getActiveForceLengthCurve().calcValue(l/Lo) and
  getForceVelocityCurve().calcValue(v/(Lo vmax)) (after the model's initSystem, which is where
  Millard2012EquilibriumMuscle adjusts its curves for the damped, rigid or undamped model),
  DeGrooteFregly2016's calcActiveForceLengthMultiplier / calcForceVelocityMultiplier, and
  Thelen2003's calcActiveFiberForceAlongTendon(1, l, v) of a copy with F0 = 1 and no
  pennation (= fal at v = 0, fv at l = Lo).

Numbers are written with repr (17 significant digits).
"""
import csv
import math
import os

import opensim as osim

HERE = os.path.dirname(os.path.abspath(__file__))


def millard(name, **kw):
    m = osim.Millard2012EquilibriumMuscle()
    m.setName(name)
    m.setMaxIsometricForce(kw.get("f0", 1000.0))
    m.setOptimalFiberLength(kw.get("lo", 0.1))
    m.setTendonSlackLength(kw.get("lts", 0.2))
    m.setPennationAngleAtOptimalFiberLength(kw.get("alpha", 0.0))
    m.setMaxContractionVelocity(kw.get("vmax", 10.0))
    if "damping" in kw:
        m.setFiberDamping(kw["damping"])
    if "rigid" in kw:
        m.set_ignore_tendon_compliance(kw["rigid"])
    if "afl" in kw:
        lo, tr, hi, slope, ymin = kw["afl"]
        c = m.upd_ActiveForceLengthCurve()
        c.setActiveFiberLengths(lo, tr, hi, slope)
        c.setMinValue(ymin)
    if "fv" in kw:
        cmax, cnear, iso, emax, enear, fe, cc, ec = kw["fv"]
        c = m.upd_ForceVelocityCurve()
        c.setCurveShape(cmax, cnear, iso, emax, enear, fe)
        c.setConcentricCurviness(cc)
        c.setEccentricCurviness(ec)
    return m


def thelen(name, **kw):
    m = osim.Thelen2003Muscle()
    m.setName(name)
    m.setMaxIsometricForce(kw.get("f0", 1000.0))
    m.setOptimalFiberLength(kw.get("lo", 0.1))
    m.setTendonSlackLength(kw.get("lts", 0.2))
    m.setPennationAngleAtOptimalFiberLength(kw.get("alpha", 0.0))
    m.setMaxContractionVelocity(kw.get("vmax", 10.0))
    for key in ("KshapeActive", "Af", "Flen", "fv_linear_extrap_threshold"):
        if key in kw:
            getattr(m, f"set_{key}")(kw[key])
    return m


def degroote(name, **kw):
    m = osim.DeGrooteFregly2016Muscle()
    m.setName(name)
    m.setMaxIsometricForce(kw.get("f0", 1000.0))
    m.setOptimalFiberLength(kw.get("lo", 0.1))
    m.setTendonSlackLength(kw.get("lts", 0.2))
    m.setPennationAngleAtOptimalFiberLength(kw.get("alpha", 0.0))
    m.setMaxContractionVelocity(kw.get("vmax", 10.0))
    if "width" in kw:
        m.set_active_force_width_scale(kw["width"])
    return m


MUSCLES = [
    # Millard defaults (damped: minimum value 0, slopes at vmax 0).
    millard("millard_default"),
    # Rajagopal's soleus curve, pennated, damped.
    millard("millard_soleus", f0=3500.0, lo=0.05, lts=0.25, alpha=0.38,
            afl=(0.25, 0.77, 1.9, 0.75, 0.0)),
    # Undamped elastic tendon: OpenSim raises the minimum value to 0.1 and the slopes at vmax
    # to half the near-vmax slopes.
    millard("millard_undamped", lo=0.08, lts=0.22, alpha=0.2, damping=0.0,
            afl=(0.5, 0.8, 1.7, 0.6, 0.02),
            fv=(0.0, 0.3, 4.0, 0.0, 0.2, 1.6, 0.5, 0.7)),
    # Rigid tendon, undamped: treated as the damped model (minimum value 0).
    millard("millard_rigid", lo=0.12, lts=0.18, alpha=0.1, damping=0.0, rigid=True,
            afl=(0.45, 0.7, 1.8, 0.8, 0.05),
            fv=(0.05, 0.2, 6.0, 0.05, 0.1, 1.5, 0.8, 0.3), vmax=8.0),
    thelen("thelen_default"),
    thelen("thelen_custom", lo=0.09, lts=0.21, alpha=0.25, vmax=8.0, KshapeActive=0.3,
           Af=0.3, Flen=1.6, fv_linear_extrap_threshold=0.9),
    degroote("degroote_default"),
    degroote("degroote_custom", lo=0.11, lts=0.19, alpha=0.3, vmax=12.0, width=1.5),
]


NAMES = [m.getName() for m in MUSCLES]


def build_model():
    model = osim.Model()
    model.setName("strength_muscles")
    body = osim.Body("slider", 1.0, osim.Vec3(0), osim.Inertia(0.01))
    model.addBody(body)
    joint = osim.SliderJoint("slider_joint", model.getGround(), body)
    joint.updCoordinate().setName("x")
    joint.updCoordinate().setRangeMin(0.0)
    joint.updCoordinate().setRangeMax(1.0)
    model.addJoint(joint)
    for m in MUSCLES:
        m.addNewPathPoint("origin", model.getGround(), osim.Vec3(0))
        m.addNewPathPoint("insertion", body, osim.Vec3(0))
        model.addForce(m)
    model.finalizeConnections()
    return model


def grid(a, b, n):
    return [a + (b - a) * i / (n - 1) for i in range(n)]


def main():
    osim.Logger.setLevelString("warn")
    os.chdir(HERE)
    path = os.path.join(HERE, "strength_muscles.osim")
    built = build_model()  # owns MUSCLES: keep it alive while they are used
    built.printToXML(path)
    model = osim.Model(path)
    state = model.initSystem()
    x = model.getCoordinateSet().get("x")
    muscle_set = model.getMuscles()
    muscles = [muscle_set.get(n) for n in NAMES]

    with open(os.path.join(HERE, "strength.csv"), "w", newline="") as f:
        f.write("# OpenSim 4.6 calcInextensibleTendonActiveFiberForce(state, 1.0), N, of the muscles\n")
        f.write("# of strength_muscles.osim at path length `length` (m, = coordinate x) and\n")
        f.write("# lengthening speed `speed` (m/s); make_strength_oracle.py\n")
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["muscle", "length", "speed", "strength"])
        for length in grid(0.17, 0.42, 26):
            for speed in grid(-1.6, 1.6, 17):
                x.setValue(state, length)
                x.setSpeedValue(state, speed)
                model.realizeVelocity(state)
                for m in muscles:
                    assert abs(m.getLength(state) - length) < 1e-14
                    assert abs(m.getLengtheningSpeed(state) - speed) < 1e-14
                    w.writerow([m.getName(), repr(length), repr(speed),
                                repr(m.calcInextensibleTendonActiveFiberForce(state, 1.0))])

    lengths = grid(0.0, 2.2, 111)
    speeds = grid(-1.3, 1.3, 131)
    with open(os.path.join(HERE, "curves.csv"), "w", newline="") as f:
        f.write("# OpenSim 4.6 muscle curves: afl(l/Lo) and fv(v/(Lo vmax)); make_strength_oracle.py\n")
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["muscle", "curve", "x", "value"])
        for m in muscles:
            name = m.getName()
            mil = osim.Millard2012EquilibriumMuscle.safeDownCast(m)
            dgf = osim.DeGrooteFregly2016Muscle.safeDownCast(m)
            the = osim.Thelen2003Muscle.safeDownCast(m)
            if mil:
                afl, fv = mil.getActiveForceLengthCurve(), mil.getForceVelocityCurve()
                rows = [("afl", l, afl.calcValue(l)) for l in lengths]
                rows += [("fv", v, fv.calcValue(v)) for v in speeds]
            elif dgf:
                rows = [("afl", l, dgf.calcActiveForceLengthMultiplier(l)) for l in lengths]
                rows += [("fv", v, dgf.calcForceVelocityMultiplier(v)) for v in speeds]
            else:
                unit = osim.Thelen2003Muscle(name + "_unit", 1.0, the.getOptimalFiberLength(),
                                             the.getTendonSlackLength(), 0.0)
                unit.setMaxContractionVelocity(the.getMaxContractionVelocity())
                for key in ("KshapeActive", "Af", "Flen", "fv_linear_extrap_threshold"):
                    getattr(unit, f"set_{key}")(getattr(the, f"get_{key}")())
                probe = osim.Model()
                probe.addForce(unit)
                probe.finalizeFromProperties()
                lo, vmax = unit.getOptimalFiberLength(), unit.getMaxContractionVelocity()
                rows = [("afl", l, unit.calcActiveFiberForceAlongTendon(1.0, l * lo, 0.0))
                        for l in lengths if l > 0]
                rows += [("fv", v, unit.calcActiveFiberForceAlongTendon(1.0, lo, v * lo * vmax))
                         for v in speeds]
            for curve, xv, value in rows:
                w.writerow([name, curve, repr(xv), repr(value)])
    print("done")


if __name__ == "__main__":
    main()
