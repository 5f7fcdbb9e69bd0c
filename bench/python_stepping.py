"""The default scenario stepped from Python with our receiver: the Python side of the cost
comparison with `cosim run` (results/python/README.md).

    PYTHONPATH=build/release/python python3 bench/python_stepping.py OUT_DIR [key=value ...]
"""
import sys

import canyon_cosim as cc

out = sys.argv[1]
sets = sys.argv[2:]
sim = cc.Simulation(None, set=sets, out=out, overwrite=True)
for step in sim:  # one Python iteration per step, reading the truth as a user would
    step.true_xy_m
print(sim.steps, "steps", sim.end)
