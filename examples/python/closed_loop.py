"""The closed loop stepped from Python with our receiver, and a plot of the track.

    PYTHONPATH=build/release/python python3 examples/python/closed_loop.py [OUT.png] [SECONDS]
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import canyon_cosim as cc  # noqa: E402

out_png = sys.argv[1] if len(sys.argv) > 1 else "closed_loop.png"
seconds = float(sys.argv[2]) if len(sys.argv) > 2 else 2.5

sim = cc.Simulation(None, set={"run.duration_s": seconds}, quiet=False)
truth, wls, fused = [], [], []
for step in sim:
    truth.append(step.true_xy_m)
    e = step.estimates
    wls.append(e["wls_xy_m"] if e["wls_valid"] else (np.nan, np.nan))
    fused.append(e["fused_xy_m"] if e["fused_valid"] else (np.nan, np.nan))
summary = sim.finish()
truth, wls, fused = map(np.array, (truth, wls, fused))
print("run directory:", sim.out)
for k, v in summary["position_error_m"].items():
    print("%-8s p50 %.3f m  p95 %.3f m" % (k, v["p50"], v["p95"]))

fig, (ax, ax2) = plt.subplots(2, 1, figsize=(8, 6))
ax.plot(truth[:, 0], truth[:, 1], "k-", label="truth")
ax.plot(wls[:, 0], wls[:, 1], ".", ms=3, label="WLS")
ax.plot(fused[:, 0], fused[:, 1], ".", ms=3, label="fused")
ax.set_xlabel("x [m]")
ax.set_ylabel("y [m]")
ax.legend()
t = np.arange(len(truth)) * 0.01
ax2.semilogy(t, np.linalg.norm(wls - truth, axis=1), label="WLS")
ax2.semilogy(t, np.linalg.norm(fused - truth, axis=1), label="fused")
ax2.set_xlabel("t [s]")
ax2.set_ylabel("position error [m]")
ax2.legend()
fig.tight_layout()
fig.savefig(out_png, dpi=120)
print("plot:", out_png)
