#!/usr/bin/env python3
"""OpenSim 4.6 Static Optimization with `use_muscle_physiology = true` on Gait10dof18musc and
Rajagopal 2016: the oracle of recruit's `strength = "opensim"`.

Provenance script, run once by hand (the project's build and tests never run Python):

    pip install opensim==4.6
    cd data/reference/opensim_so_physiology && python3 make_so_physiology_oracle.py [gait10dof|rajagopal]

The recipes are those of ../opensim_so/make_so_oracle.py (Gait10dof18musc: all 151 frames,
IPOPT tolerance 1e-4, OpenSim's default) and ../opensim_so_rajagopal/make_so_oracle.py
(Rajagopal: 0.45-0.85 s, 41 frames, tolerance 1e-6): their `write_setup` functions are
imported and run unchanged except that `use_muscle_physiology` is switched on, so the
kinematics, loads, actuators, window and solver settings are theirs (and the q, u, udot SO
saw are those folders' so_kinematics.csv). Writes into this folder, per model:

- <name>_setup.xml: the setup that was run (paths relative to this folder);
- <name>_StaticOptimization_activation.sto and _force.sto: OpenSim's own output (muscles:
  activation a, and force a * calcInextensibleTendonActiveFiberForce(s, 1));
- <name>_failed_frames.csv: frames where IPOPT reported failure (from OpenSim's log);
- <name>_timing.csv: wall and CPU time of the run with the load average.
"""
import importlib.util
import os
import sys
import time

import opensim as osim

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "../../../../shared/data/opensim")

RUNS = {
    "gait10dof": ("../opensim_so/make_so_oracle.py", "gait10dof18musc", "gait10dof_SO_physiology"),
    "rajagopal": ("../opensim_so_rajagopal/make_so_oracle.py", "rajagopal2016",
                  "rajagopal_walk_SO_physiology"),
}


def recipe(path):
    spec = importlib.util.spec_from_file_location("recipe", os.path.join(HERE, path))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    module.HERE = HERE  # its rel() then writes paths relative to this folder
    return module


def run(key):
    script, folder, name = RUNS[key]
    module = recipe(script)
    setup = os.path.join(HERE, f"{name}_setup.xml")
    module.write_setup(os.path.join(DATA, folder), setup, name=name, states=False)
    text = open(setup).read()
    flag = "<use_muscle_physiology>false</use_muscle_physiology>"
    assert text.count(flag) == 1, "the recipe's SO must say use_muscle_physiology false"
    open(setup, "w").write(text.replace(flag, "<use_muscle_physiology>true</use_muscle_physiology>"))
    log = os.path.join(HERE, f"{name}.log")
    osim.Logger.setLevelString("info")
    osim.Logger.removeFileSink()
    osim.Logger.addFileSink(log)
    load = os.getloadavg()[0]
    tool = osim.AnalyzeTool(setup)
    t0, c0 = time.perf_counter(), time.process_time()
    ok = tool.run()
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    osim.Logger.removeFileSink()
    if not ok:
        sys.exit("AnalyzeTool failed")
    failed = [line.split("time = ")[1].rstrip(".\n") for line in open(log)
              if "could not find a solution at time" in line]
    os.remove(log)
    with open(os.path.join(HERE, f"{name}_failed_frames.csv"), "w") as f:
        f.write("# frames where IPOPT reported failure\ntime\n")
        for t in failed:
            f.write(f"{t}\n")
    with open(os.path.join(HERE, f"{name}_timing.csv"), "w") as f:
        f.write(f"# measured {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, "
                f"OpenSim {osim.__version__}, shared 2-core machine\n")
        f.write("what,value\n")
        f.write(f"loadavg_1min_before,{load:.2f}\ntool_run_wall,{wall:.3f}\ntool_run_cpu,{cpu:.3f}\n")
    leftover = os.path.join(HERE, f"{name}_StaticOptimization_controls.xml")
    if os.path.exists(leftover):
        os.remove(leftover)
    print(key, "wall", wall, "cpu", cpu, "failed", failed)


def main():
    os.chdir(HERE)
    keys = sys.argv[1:] or list(RUNS)
    for k in keys:
        run(k)


if __name__ == "__main__":
    main()
