#!/usr/bin/python3
"""Error budget of one run directory (metrics.mcrb_every_steps > 0; docs/crlb.md).

Reads RUN/mcrb.csv and RUN/summary.json and writes
  RUN/mcrb_budget.md   the budget table: per estimator the RMS of the measured position error
                       and of its parts (model limit, grid and greedy, noise, localisation),
                       their quadrature sum over the measured RMS, the share of bounded steps
                       below the LB; the reference paths' delay budget; the GOSPA figures beside
                       the closest-counterpart channel_error figures
  RUN/mcrb_budget.png  left: CDFs of the pose LB, MCRB, model limit, classic CRLB and the
                       estimators' errors on the bounded steps (log x); right: the RMS parts
                       per estimator as stacked squares (each bar's height is the quadrature
                       sum; the dot is the measured RMS)
Usage: scripts/mcrb_budget.py RUN
"""

import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ESTIMATORS = ["wls", "ekf", "ukf", "vpchat", "fused"]


def load(run):
    path = os.path.join(run, "mcrb.csv")
    if not os.path.isfile(path):
        sys.exit(f"mcrb_budget: {path} does not exist (run with metrics.mcrb_every_steps > 0)")
    with open(path, newline="") as f:
        rows = [r for r in csv.DictReader(f)]
    with open(os.path.join(run, "summary.json")) as f:
        summary = json.load(f)
    return rows, summary


def column(rows, key):
    out = []
    for r in rows:
        try:
            x = float(r[key])
        except (KeyError, ValueError):
            continue
        if math.isfinite(x):
            out.append(x)
    return np.array(out)


def fmt(x, digits=3):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return f"{x:.{digits}g}"


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    run = sys.argv[1]
    rows, summary = load(run)
    bounded = [r for r in rows if r["computed"] == "1" and r["lb_position_m"] != "nan"]
    budget = summary.get("error_budget", {})
    mcrb = summary.get("mcrb", {})
    lines = [f"# Error budget of {os.path.basename(os.path.abspath(run))}", ""]
    lines.append(
        f"Misspecified bound every {mcrb.get('every_steps')} steps: {mcrb.get('computed_steps')} "
        f"computed, {mcrb.get('bounded_steps')} bounded. RMS over the bounded steps, m."
    )
    lines.append("")
    lines.append(
        "| estimator | steps | measured | model limit | grid+greedy | noise | localisation | "
        "quadrature sum / measured | share below LB | p50 / LB p50 |"
    )
    lines.append("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    pos = budget.get("position_m", {})
    for e in ESTIMATORS:
        if e not in pos:
            continue
        b = pos[e]
        lines.append(
            f"| {e} | {b['steps']} | {fmt(b['measured_rms'])} | {fmt(b['model_limit_rms'])} | "
            f"{fmt(b['grid_greedy_rms'])} | {fmt(b['noise_rms'])} | {fmt(b['localisation_rms'])} | "
            f"{fmt(b['quadrature_sum_over_measured'])} | "
            f"{fmt(mcrb.get('share_of_steps_below_lb', {}).get(e))} | "
            f"{fmt(mcrb.get('error_p50_over_lb_p50', {}).get(e))} |"
        )
    allp = pos.get("all_steps", {})
    lines.append("")
    lines.append(
        f"Pose bound p50: LB {fmt(mcrb.get('position_lb_m', {}).get('p50'))} m, MCRB "
        f"{fmt(mcrb.get('position_mcrb_m', {}).get('p50'))} m, model limit "
        f"{fmt(mcrb.get('position_model_limit_m', {}).get('p50'))} m, classic CRLB "
        f"{fmt(mcrb.get('position_crlb_m', {}).get('p50'))} m; noise RMS realised "
        f"{fmt(allp.get('noise_rms'))} m vs MCRB RMS {fmt(allp.get('mcrb_rms'))} m."
    )
    lines.append("")
    lines.append("| reference paths | n | measured | model limit | grid+greedy | noise | quadrature sum / measured |")
    lines.append("| --- | --- | --- | --- | --- | --- | --- |")
    for key, name in [("reference_path_delay_ns", "delay, ns"), ("reference_path_aoa_az_deg", "AoA az, deg")]:
        b = budget.get(key)
        if not b:
            continue
        lines.append(
            f"| {name} | {b['reference_paths']} | {fmt(b['measured_rms'])} | {fmt(b['model_limit_rms'])} | "
            f"{fmt(b['grid_greedy_rms'])} | {fmt(b['noise_rms'])} | {fmt(b['quadrature_sum_over_measured'])} |"
        )
    g = summary.get("channel_gospa", {})
    ce = summary.get("channel_error", {})
    if g:
        lines.append("")
        lines.append(
            f"GOSPA (alpha 2, p {g['order']}, c {g['cutoff']} cells; cells {fmt(g['delay_scale_ns'])} ns, "
            f"AoA {fmt(g['aoa_scale_deg'])} deg, AoD {fmt(g['aod_scale_deg'])} deg; truth: paths within "
            f"{g['strong_path_range_db']} dB of the strongest), {g['array_steps']} array-steps:"
        )
        lines.append("")
        lines.append("| | p50 | p80 | p95 | mean |")
        lines.append("| --- | --- | --- | --- | --- |")
        for key in ["gospa", "assigned_rms_distance", "missed_strong_paths", "false_paths",
                    "assigned_delay_error_ns", "assigned_aoa_az_error_deg", "assigned_aod_az_error_deg"]:
            v = g.get(key) or {}
            lines.append(f"| {key} | {fmt(v.get('p50'))} | {fmt(v.get('p80'))} | {fmt(v.get('p95'))} | {fmt(v.get('mean'))} |")
        for key in ["delay_ns", "aoa_az_deg", "aod_az_deg"]:
            v = ce.get(key) or {}
            lines.append(f"| closest counterpart {key} (channel_error) | {fmt(v.get('p50'))} | {fmt(v.get('p80'))} | {fmt(v.get('p95'))} | |")
    text = "\n".join(lines) + "\n"
    with open(os.path.join(run, "mcrb_budget.md"), "w") as f:
        f.write(text)
    print(text)

    fig, ax = plt.subplots(1, 2, figsize=(12, 4.5))
    curves = [("lb_position_m", "LB (pose)"), ("mcrb_position_m", "MCRB (pose)"),
              ("model_position_m", "model limit |p0 - p_bar|"), ("crlb_position_m", "classic CRLB")]
    curves += [(f"{e}_error_m", e) for e in ESTIMATORS]
    for key, name in curves:
        v = np.sort(column(bounded, key))
        v = v[v > 0]
        if len(v) == 0:
            continue
        style = "--" if key in ("lb_position_m", "mcrb_position_m", "crlb_position_m", "model_position_m") else "-"
        ax[0].step(v, np.arange(1, len(v) + 1) / len(v), style, where="post", label=name)
    ax[0].set_xscale("log")
    ax[0].set_xlabel("position [m]")
    ax[0].set_ylabel("CDF over the bounded steps")
    ax[0].legend(fontsize=7)
    ax[0].grid(True, which="both", alpha=0.3)
    names = [e for e in ESTIMATORS if e in pos]
    parts = [("model_limit_rms", "model limit"), ("grid_greedy_rms", "grid+greedy"),
             ("noise_rms", "noise"), ("localisation_rms", "localisation")]
    bottom = np.zeros(len(names))
    for key, label in parts:
        sq = np.array([pos[e][key] ** 2 for e in names])
        ax[1].bar(names, sq, bottom=bottom, label=label)
        bottom += sq
    ax[1].plot(names, [pos[e]["measured_rms"] ** 2 for e in names], "ko", label="measured")
    ax[1].set_yscale("log")
    ax[1].set_ylabel("mean square [m^2]")
    ax[1].legend(fontsize=7)
    ax[1].set_title("error budget (squares add when uncorrelated)")
    fig.tight_layout()
    fig.savefig(os.path.join(run, "mcrb_budget.png"), dpi=110)


if __name__ == "__main__":
    main()
