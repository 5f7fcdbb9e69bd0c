"""A receiver written in Python (LOS-only least squares, beams at the last fix) in the closed
loop, with ours beside it on the same measurements.

    PYTHONPATH=build/release/python python3 examples/python/compare_receivers.py [SECONDS] [OUT]
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import canyon_cosim as cc  # noqa: E402
from los_receiver import LosLeastSquares  # noqa: E402

seconds = float(sys.argv[1]) if len(sys.argv) > 1 else 1.0
out = sys.argv[2] if len(sys.argv) > 2 else None
sim = cc.Simulation(None, set={"run.duration_s": seconds, "metrics.crlb": False}, out=out,
                    receiver=LosLeastSquares(), beside=["canyon"], quiet=False)
summary = sim.run()
print("run directory:", sim.out)
print(cc.side_by_side(summary, primary=sim.receiver_name))
t = summary["timing_ms_per_step"]
print("python receiver %.1f ms/step; ours beside it: fmomp %.1f ms/step"
      % (t["python_receiver"], summary["beside"]["canyon"]["timing_ms_per_step"]["fmomp"]))
