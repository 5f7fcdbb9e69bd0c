#!/usr/bin/python3
"""Motion of `cosim calibrate-driver`: plot_driver_calibration.py SERIES.csv SPECTRUM.csv OUT.png

SERIES.csv: set,trajectory,step,time_s,heading_deviation_deg,lateral_deviation_m (the recorded
trajectories and the first validation runs of the fitted and the configured driver).
SPECTRUM.csv: frequency_hz and one column per set, the heading's Welch spectrum in deg^2/Hz.
Draws the heading about its mean over time (left) and the spectra (right). Written to a
temporary name, then renamed.
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

STYLE = {
    "recorded": ("black", "authors' recorded"),
    "cosim_fitted": ("tab:red", "cosim, fitted driver"),
    "cosim_configured": ("tab:blue", "cosim, configured driver"),
    "model_fitted": ("tab:orange", "driver model alone, fitted"),
}


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def main(argv):
    if len(argv) != 4:
        sys.stderr.write("usage: plot_driver_calibration.py SERIES.csv SPECTRUM.csv OUT.png\n")
        return 2
    try:
        series, spectrum = read(argv[1]), read(argv[2])
    except OSError as e:
        sys.stderr.write(f"plot_driver_calibration.py: {e}\n")
        return 1
    fig, (ax_t, ax_f) = plt.subplots(1, 2, figsize=(12, 4.2))
    lines = {}
    for r in series:
        lines.setdefault((r["set"], r["trajectory"]), []).append(
            (float(r["time_s"]), float(r["heading_deviation_deg"])))
    labelled = set()
    for (name, traj), pts in lines.items():
        colour, label = STYLE.get(name, ("gray", name))
        ax_t.plot([p[0] for p in pts], [p[1] for p in pts], color=colour, lw=1.2 if name == "recorded" else 0.8,
                  alpha=1.0 if name == "recorded" else 0.7, label=None if name in labelled else label)
        labelled.add(name)
    ax_t.set_xlabel("time in the trajectory [s]")
    ax_t.set_ylabel("heading about its mean [deg]")
    ax_t.grid(alpha=0.3)
    ax_t.legend(fontsize=8)
    f = [float(r["frequency_hz"]) for r in spectrum]
    for name in ("recorded", "model_fitted", "cosim_fitted", "cosim_configured"):
        if name not in spectrum[0]:
            continue
        pts = [(fi, float(r[name])) for fi, r in zip(f, spectrum)
               if fi > 0 and not math.isnan(float(r[name])) and float(r[name]) > 0]
        if pts:
            colour, label = STYLE[name]
            ax_f.loglog([p[0] for p in pts], [p[1] for p in pts], color=colour, label=label,
                        ls="--" if name == "model_fitted" else "-")
    ax_f.set_xlabel("frequency [Hz]")
    ax_f.set_ylabel("heading PSD [deg$^2$/Hz]")
    ax_f.grid(alpha=0.3, which="both")
    ax_f.legend(fontsize=8)
    fig.tight_layout()
    tmp = argv[3] + ".tmp.png"
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, argv[3])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
