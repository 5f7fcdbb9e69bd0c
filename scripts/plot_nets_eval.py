#!/usr/bin/python3
"""Plots of `cosim evaluate-nets`: plot_nets_eval.py EVAL_DIR [OUT_PNG] [OUT_TABLE_MD]

Reads EVAL_DIR/steps.csv and EVAL_DIR/summary.json and writes (default: next to EVAL_DIR)
  nets_eval.png  (a) CDF of VO-ChAT's orientation error, (b) CDFs of the position error of WLS
                 with the VO-ChAT / true / no orientation, the EKF, VP-ChAT and the UKF, as the
                 paper's Fig. 7a and Fig. 9;
  table.md       the 50 / 80 / 95th percentiles and the availability (share of the steps the
                 estimator gave an output; markdown), next to the paper's values.
Files are written to temporary names, then renamed.
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# (summary key, csv column, label, paper's p50 / p80 / p95 or None)
POSITION = [
    ("wls_no_orientation", "wls_none_err_m", "WLS, no orientation compensation", None),
    ("wls_vochat", "wls_vochat_err_m", "WLS, VO-ChAT orientation", (1.06, 2.26, 3.88)),
    ("wls_true_orientation", "wls_true_err_m", "WLS, true orientation", None),
    ("ekf", "ekf_err_m", "EKF (on the VO-ChAT WLS fixes)", None),
    ("ukf_dataset_run", "ukf_err_m", "UKF [Bader 2024] (dataset run)", None),
    ("fused", "fused_err_m", "fused 4-array pose", None),
    ("vpchat_else_ekf", "vpchat_or_ekf_err_m", "VP-ChAT, EKF where it did not run", None),
    ("vpchat", "vpchat_err_m", "VP-ChAT (steps it ran)", (0.15, 0.27, 0.43)),
]
PAPER_ORIENTATION = (0.23, 0.46, 0.73)


def column(rows, name):
    out = []
    for r in rows:
        v = r.get(name, "")
        if v not in ("", "nan"):
            x = float(v)
            if math.isfinite(x):
                out.append(x)
    return sorted(out)


def cdf(ax, values, label, **kw):
    if not values:
        return
    n = len(values)
    ax.step(values, [(i + 1) / n for i in range(n)], where="post", label=label, **kw)


def percentiles_row(name, stats, paper):
    if not stats:
        return None
    cells = [f"{stats['p50']:.3f}", f"{stats['p80']:.3f}", f"{stats['p95']:.3f}"]
    ref = " / ".join(f"{p:g}" for p in paper) if paper else ""
    avail = stats.get("availability")
    avail = f"{100 * avail:.1f} %" if avail is not None else ""
    return (f"| {name} | " + " | ".join(cells) + f" | {stats.get('steps', '')} | {avail} | "
            f"{ref} |")


def main(argv):
    if len(argv) < 2:
        sys.stderr.write("usage: plot_nets_eval.py EVAL_DIR [OUT_PNG] [OUT_TABLE_MD]\n")
        return 2
    src = argv[1]
    parent = os.path.dirname(os.path.abspath(src))
    png = argv[2] if len(argv) > 2 else os.path.join(parent, "nets_eval.png")
    table = argv[3] if len(argv) > 3 else os.path.join(parent, "table.md")
    try:
        with open(os.path.join(src, "steps.csv"), newline="") as f:
            rows = list(csv.DictReader(f))
        with open(os.path.join(src, "summary.json")) as f:
            summary = json.load(f)
    except (OSError, ValueError) as e:
        sys.stderr.write(f"plot_nets_eval.py: cannot read {src}: {e}\n")
        return 1

    # VP-ChAT's input: the WLS fix (the paper's) or the fused pose (cosim train vp --fix).
    fix = summary.get("vpchat_fix")
    fix_name = {"wls": "the WLS fix", "fused": "the fused pose"}.get(fix, fix)
    position = [(k, c, f"{lab}, corrects {fix_name}" if fix and k.startswith("vpchat") else lab,
                 p) for k, c, lab, p in POSITION]

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    orient = column(rows, "orientation_error_deg")
    cdf(ax1, orient, "VO-ChAT", color="tab:red", lw=1.6)
    cdf(ax1, column(rows, "prior_orientation_error_deg"), "road direction (constant)",
        color="tab:gray")
    cdf(ax1, column(rows, "ekf_orientation_error_deg"), "EKF heading", color="tab:orange")
    for q, p in zip((0.5, 0.8, 0.95), PAPER_ORIENTATION):
        ax1.plot([p], [q], "k+", ms=8)
    ax1.plot([], [], "k+", label="paper (p50 / p80 / p95)")
    ax1.set_xlabel("orientation error [deg]")
    ax1.set_ylabel("CDF")
    ax1.set_xlim(0, max(1.5, orient[int(0.98 * (len(orient) - 1))] if orient else 1.5))
    ax1.grid(True, alpha=0.3)
    ax1.legend(fontsize=8, loc="lower right")
    ax1.set_title("(a) orientation tracking, test trajectories", fontsize=10)

    styles = ["tab:gray", "tab:blue", "tab:cyan", "tab:orange", "tab:purple", "tab:green",
              "tab:pink", "tab:red"]
    for (key, col, label, _), color in zip(position, styles):
        cdf(ax2, column(rows, col), label, color=color, lw=1.6 if key == "vpchat" else 1.1)
    for q, p in zip((0.5, 0.8, 0.95), POSITION[-1][3]):
        ax2.plot([p], [q], "k+", ms=8)
    ax2.plot([], [], "k+", label="paper VP-ChAT (p50 / p80 / p95)")
    ax2.set_xscale("log")
    ax2.set_xlim(0.02, 20)
    ax2.set_xlabel("position error [m]")
    ax2.set_ylabel("CDF")
    ax2.grid(True, which="both", alpha=0.3)
    ax2.legend(fontsize=7, loc="lower right")
    ax2.set_title("(b) position tracking, test trajectories", fontsize=10)
    fig.tight_layout()
    tmp = png + ".tmp.png"
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, png)

    lines = [
        "| estimator | p50 | p80 | p95 | steps | availability | paper p50 / p80 / p95 |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    o = summary.get("orientation_error_deg", {}).get("vochat")
    row = percentiles_row("VO-ChAT orientation error [deg]", o, PAPER_ORIENTATION)
    if row:
        lines.append(row)
    for key, label in (("road_direction_prior", "road direction (constant heading) [deg]"),
                       ("ekf", "EKF heading [deg]")):
        row = percentiles_row(label, summary.get("orientation_error_deg", {}).get(key), None)
        if row:
            lines.append(row)
    pos = summary.get("position_error_m", {})
    for key, _, label, paper in position:
        row = percentiles_row(label + " [m]", pos.get(key), paper)
        if row:
            lines.append(row)
    t = summary.get("timing_ms_per_step", {}).get("nets")
    if t:
        lines.append(percentiles_row("VO-ChAT + VP-ChAT inference [ms / step]", t, None))
    text = "\n".join(lines) + "\n"
    tmp = table + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, table)
    sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
