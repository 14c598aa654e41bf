#!/usr/bin/env python3
"""Check behind README "Strength as OpenSim computes it": OpenSim 4.6's lengthening speed of a
wrapped path (gasmed_l of Rajagopal at SO's frame 0.84 s) against the central difference of its
own length along the motion (q +- h u). Run: python3 wrapped_speed_check.py (prints both)."""
import opensim as osim, csv
osim.Logger.setLevelString("error")
m = osim.Model("../../../../shared/data/opensim/rajagopal2016/subject_scaled_walk.osim")
s = m.initSystem()
rows = [r for r in csv.reader(l for l in open("../opensim_so_rajagopal/so_kinematics.csv") if not l.startswith("#"))]
head, data = rows[0], [[float(v) for v in r] for r in rows[1:]]
k = min(range(len(data)), key=lambda i: abs(data[i][0]-0.84))
cs = m.getCoordinateSet()
def setq(h):
    for i in range(cs.getSize()):
        c = cs.get(i); n = c.getName()
        q = data[k][head.index(n+"_q")]; u = data[k][head.index(n+"_u")]
        c.setValue(s, q + h*u, False); c.setSpeedValue(s, u)
    m.assemble(s); m.realizeVelocity(s)
mus = m.getMuscles().get("gasmed_l")
setq(0.0); L0 = mus.getLength(s); V = mus.getLengtheningSpeed(s); F = mus.calcInextensibleTendonActiveFiberForce(s, 1.0)
h = 1e-5
setq(h); Lp = mus.getLength(s); setq(-h); Lm = mus.getLength(s)
print("t", data[k][0], "L", L0, "V(OpenSim)", V, "dL/dt numeric", (Lp-Lm)/(2*h), "strength", F)
