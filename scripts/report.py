#!/usr/bin/python3
"""Report of a sweep directory or a run directory (called by `cosim report DIR`).

Writes DIR/report.md (tables: metrics per job, and per value of every swept axis with the errors
pooled over the steps of all jobs with that value) and the plots in DIR/report/:

  cdf_position_error.png      CDF of the position error per estimator (all jobs pooled), with the
                              CDF of the per-step Cramer-Rao bound (metrics.crlb) on the same
                              axes (then logarithmic: the bound is orders of magnitude below)
  cdf_orientation_error.png   the same for the orientation error (when an estimator has one)
  error_vs_<axis>.png         p50 / p95 of the position error against each swept axis
  trajectory.png              one trajectory: top view true vs tracked, position error and heading
                              over time, intervals without LOS shaded

Per-step errors come from each run's records.h5 when it exists (every estimator of
cosim/records/TrajectoryRecord.h), else from tracking.csv (columns <estimator>_error_m, -1 = no fix).
Estimators that did not run are simply absent. LOS comes from records.h5 or radio.csv.
"""

import argparse
import csv
import json
import math
import os
import shutil
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

STANDARD_AXES = [
    "ego.speed_kmh",
    "ego.lane",
    "traffic.density_veh_per_km_per_lane",
    "traffic.truck_share",
    "run.seed",
]
AXIS_LABELS = {
    "ego.speed_kmh": "ego desired speed [km/h]",
    "ego.lane": "ego lane",
    "traffic.density_veh_per_km_per_lane": "traffic density [veh/km/lane]",
    "traffic.truck_share": "truck share",
    "run.seed": "seed",
}
ESTIMATOR_ORDER = ["wls", "ekf", "ukf", "fused", "vpchat"]
ORIENTATION_ORDER = ["vochat", "fused"]
ARRAYS = ["front", "back", "right", "left"]


def read_ini(path):
    values, section = {}, ""
    try:
        with open(path) as f:
            for line in f:
                line = line.strip()
                if not line or line[0] in "#;":
                    continue
                if line.startswith("[") and line.endswith("]"):
                    section = line[1:-1].strip()
                elif "=" in line:
                    k, v = line.split("=", 1)
                    values[section + "." + k.strip()] = v.strip()
    except OSError:
        pass
    return values


def as_number(text):
    try:
        v = float(text)
        return int(v) if v == int(v) and abs(v) < 1e15 else v
    except (TypeError, ValueError):
        return text


def load_jobs(root):
    """The jobs of a sweep (sweep.json from `cosim merge`) or the one run of a run directory."""
    sweep_file = os.path.join(root, "sweep.json")
    if os.path.exists(os.path.join(root, "summary.json")):
        with open(os.path.join(root, "summary.json")) as f:
            summary = json.load(f)
        ini = read_ini(os.path.join(root, "config.ini"))
        end = summary.get("end", "completed")
        return [], [{
            "id": os.path.basename(os.path.normpath(root)),
            "status": "done" if end in ("completed", "ego_reached_road_end") else "stopped",
            "result_dir": root,
            "config": {k: as_number(ini.get(k, "")) for k in STANDARD_AXES},
            "summary": summary,
            "message": summary.get("end_message", ""),
        }]
    if not os.path.exists(sweep_file):
        sys.exit(f"report.py: {root}: neither summary.json nor sweep.json (run `cosim merge`)")
    with open(sweep_file) as f:
        sweep = json.load(f)
    return sweep.get("axes", []), sweep.get("jobs", [])


def provenance_lines(jobs):
    """One line per distinct build among the jobs' summary.json "provenance" (cosim --version)."""
    builds = {}
    for j in jobs:
        p = (j.get("summary") or {}).get("provenance")
        key = json.dumps({k: v for k, v in p.items() if k != "cpu_supports"}, sort_keys=True) \
            if p else ""
        builds.setdefault(key, (p, []))[1].append(j["id"])
    lines = []
    for key, (p, ids) in builds.items():
        who = f"{len(ids)} job(s)" if len(jobs) > 1 else "this run"
        if not p:
            lines.append(f"{who}: no provenance (written before cosim recorded it)")
            continue
        dirty = {"yes": ", UNCOMMITTED CHANGES", "unknown": ", no git"}.get(
            p.get("source_dirty"), "")
        lines.append(f"{who}: cosim {p.get('version')} {p.get('git_describe')} "
                     f"(commit {p.get('git_commit')}{dirty}), {p.get('build_type')}, "
                     f"{p.get('compiler')}, compiled for {p.get('instruction_set')}")
    return lines


def read_csv(path):
    try:
        with open(path, newline="") as f:
            return list(csv.DictReader(f))
    except OSError:
        return []


def wrap_deg(d):
    return (d + 180.0) % 360.0 - 180.0


def load_steps(run_dir):
    """Per-step truth, estimates and LOS of one run: a dict of numpy arrays (missing = absent)."""
    out = {"position": {}, "orientation": {}, "xy": {}, "bound": {}}
    h5 = os.path.join(run_dir, "records.h5")
    if os.path.exists(h5):
        try:
            import h5py

            with h5py.File(h5, "r") as f:
                groups = sorted(f["trajectories"].keys())
                g = f["trajectories"][groups[0]]
                true_xy = np.asarray(g["true_xy_m"], dtype=float)
                out["time_s"] = np.asarray(g["time_s"], dtype=float)
                out["true_xy"] = true_xy
                out["true_heading_deg"] = np.degrees(np.asarray(g["true_heading_rad"], float))
                if "los" in g:
                    out["los"] = np.asarray(g["los"], dtype=bool)
                for est in ESTIMATOR_ORDER:
                    if f"{est}_valid" not in g or f"{est}_xy_m" not in g:
                        continue
                    valid = np.asarray(g[f"{est}_valid"], dtype=bool)
                    if not valid.any():
                        continue
                    xy = np.asarray(g[f"{est}_xy_m"], dtype=float)
                    err = np.linalg.norm(xy - true_xy, axis=1)
                    out["position"][est] = err[valid]
                    out["xy"][est] = (np.where(valid, xy[:, 0], np.nan),
                                      np.where(valid, xy[:, 1], np.nan),
                                      np.where(valid, err, np.nan))
                if "crlb" in g:  # the per-step Cramer-Rao bound (metrics.crlb)
                    pos = np.asarray(g["crlb/position_m"], dtype=float)
                    hdg = np.degrees(np.asarray(g["crlb/heading_rad"], dtype=float))
                    out["bound"]["position"] = pos[np.isfinite(pos)]
                    out["bound"]["orientation"] = hdg[np.isfinite(hdg)]
                # The heading estimators: VO-ChAT and the fused 4-array pose (tracker.fused).
                for est in ORIENTATION_ORDER:
                    if f"{est}_valid" not in g or f"{est}_heading_rad" not in g:
                        continue
                    valid = np.asarray(g[f"{est}_valid"], dtype=bool)
                    if not valid.any():
                        continue
                    hdg = np.degrees(np.asarray(g[f"{est}_heading_rad"], float))
                    err = np.abs(wrap_deg(hdg - out["true_heading_deg"]))
                    out["orientation"][est] = err[valid]
                    out.setdefault("heading_est", {})[est] = np.where(valid, hdg, np.nan)
            out["source"] = "records.h5"
            return out
        except Exception as e:  # a partial or other-version file: fall back to the CSVs
            print(f"report.py: {h5}: {e}; using the CSV records", file=sys.stderr)
            out = {"position": {}, "orientation": {}, "xy": {}, "bound": {}}

    ego = read_csv(os.path.join(run_dir, "ego.csv"))
    if ego:
        out["time_s"] = np.array([float(r["time_s"]) for r in ego])
        out["true_xy"] = np.array([[float(r["x_m"]), float(r["y_m"])] for r in ego])
        out["true_heading_deg"] = np.array([float(r["heading_deg"]) for r in ego])
    tracking = read_csv(os.path.join(run_dir, "tracking.csv"))
    if tracking:
        n = len(ego) if ego else len(tracking)
        columns = tracking[0].keys()
        names = [c[: -len("_error_m")] for c in columns if c.endswith("_error_m")]
        names = [e for e in ESTIMATOR_ORDER if e in names] + [
            e for e in names if e not in ESTIMATOR_ORDER]
        for est in names:
            err = np.full(n, np.nan)
            x = np.full(n, np.nan)
            y = np.full(n, np.nan)
            for r in tracking:
                k = int(r["step"])
                e = float(r[f"{est}_error_m"])
                if 0 <= k < n and e >= 0:
                    err[k] = e
                    if f"{est}_x_m" in r:
                        x[k], y[k] = float(r[f"{est}_x_m"]), float(r[f"{est}_y_m"])
            if np.isfinite(err).any():
                out["position"][est] = err[np.isfinite(err)]
                out["xy"][est] = (x, y, err)
        for c, kind, scale in (("crlb_position_m", "position", 1.0),
                               ("crlb_heading_deg", "orientation", 1.0)):
            if c in columns:
                v = np.array([float(r[c]) for r in tracking]) * scale
                out["bound"][kind] = v[np.isfinite(v)]
        for c in columns:  # orientation estimators, when the CSV has them
            if c.endswith("_heading_error_deg"):
                v = np.array([float(r[c]) for r in tracking])
                out["orientation"][c[: -len("_heading_error_deg")]] = np.abs(v[v >= -180])
        if ego and len(tracking) == len(ego):  # estimated headings (deg, nan when none)
            for est in ORIENTATION_ORDER:
                c = f"{est}_heading_deg"
                if c not in columns:
                    continue
                hdg = np.array([float(r[c]) for r in tracking])
                if np.isfinite(hdg).any():
                    out.setdefault("heading_est", {})[est] = hdg
                    if est not in out["orientation"]:
                        err = np.abs(wrap_deg(hdg - out["true_heading_deg"]))
                        out["orientation"][est] = err[np.isfinite(err)]
    radio = read_csv(os.path.join(run_dir, "radio.csv"))
    if radio:
        steps = max(int(r["step"]) for r in radio) + 1
        los = np.zeros((steps, len(ARRAYS)), dtype=bool)
        for r in radio:
            los[int(r["step"]), int(r["array"])] = r["los"] == "1"
        out["los"] = los
    out["source"] = "CSV records"
    return out


def load_lb(run_dir):
    """The pose LB of the misspecified bound on its computed steps (mcrb.csv), or None."""
    rows = read_csv(os.path.join(run_dir, "mcrb.csv"))
    v = np.array([float(r["lb_position_m"]) for r in rows if "lb_position_m" in r])
    v = v[np.isfinite(v)]
    return v if len(v) else None


def percentiles(v):
    if v is None or len(v) == 0:
        return None
    return {"p50": float(np.percentile(v, 50)), "p80": float(np.percentile(v, 80)),
            "p95": float(np.percentile(v, 95)), "mean": float(np.mean(v)), "n": len(v)}


def fmt(v, digits=3):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    if isinstance(v, float):
        return f"{v:.{digits}f}"
    return str(v)


def fmt_value(v):
    """A config value as given (0.5, 60, 1e-05)."""
    return f"{v:g}" if isinstance(v, float) else fmt(v)


def get(d, dotted):
    for k in dotted.split("."):
        if not isinstance(d, dict) or k not in d:
            return None
        d = d[k]
    return d


def availability(summary, estimator):
    """ " (93 %)": the share of steps the estimator gave an output; empty for older summaries."""
    a = get(summary, f"availability.{estimator}")
    return f" ({100 * a:.0f} %)" if isinstance(a, (int, float)) else ""


def ordered(names, preferred):
    return [p for p in preferred if p in names] + sorted(n for n in names if n not in preferred)


def md_table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def shade_los(ax, time_s, los):
    """Intervals without LOS at any array (red) and with LOS at some arrays only (yellow)."""
    if los is None or time_s is None:
        return
    n = min(len(time_s), len(los))
    dt = time_s[1] - time_s[0] if n > 1 else 0.01
    none = ~los[:n].any(axis=1)
    some = los[:n].any(axis=1) & ~los[:n].all(axis=1)
    for mask, color, label in ((none, "tab:red", "no LOS at any array"),
                               (some, "gold", "LOS blocked at some arrays")):
        for i, (k, j) in enumerate(intervals(mask)):
            ax.axvspan(time_s[k] - dt / 2, time_s[j] + dt / 2, color=color, alpha=0.25,
                       lw=0, label=label if i == 0 else None)


def legend(ax, **kwargs):
    """A legend when the axes have labelled artists (matplotlib warns otherwise)."""
    if ax.get_legend_handles_labels()[0]:
        ax.legend(**kwargs)


def plot_cdf(path, pooled, xlabel, title, bound=None, lb=None):
    """A CDF per estimator; with `bound` (per-step values) the bound's CDF, dashed black, on the
    same axes, which are then logarithmic in x; with `lb` the misspecified bound's LB (every N
    steps, mcrb.csv), dotted black."""
    fig, ax = plt.subplots(figsize=(6, 4))
    for est, v in pooled.items():
        v = np.sort(v)
        ax.step(v, np.arange(1, len(v) + 1) / len(v), where="post", label=f"{est} (n={len(v)})")
    if bound is not None and len(bound) > 0:
        b = np.sort(bound)
        ax.step(b, np.arange(1, len(b) + 1) / len(b), where="post", color="black", ls="--",
                label=f"Cramer-Rao bound (n={len(b)})")
        ax.set_xscale("log")
    if lb is not None and len(lb) > 0:
        b = np.sort(lb)
        ax.step(b, np.arange(1, len(b) + 1) / len(b), where="post", color="black", ls=":",
                label=f"misspecified bound LB (n={len(b)})")
        ax.set_xscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("CDF")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.set_ylim(0, 1)
    legend(ax)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_vs_axis(path, key, values, stats, estimators):
    fig, ax = plt.subplots(figsize=(6, 4))
    numeric = all(isinstance(v, (int, float)) for v in values)
    xs = values if numeric else list(range(len(values)))
    for i, est in enumerate(estimators):
        p50 = [stats[v][est]["p50"] if stats[v].get(est) else np.nan for v in values]
        p95 = [stats[v][est]["p95"] if stats[v].get(est) else np.nan for v in values]
        color = f"C{i}"
        ax.plot(xs, p50, "o-", color=color, label=f"{est} p50")
        ax.plot(xs, p95, "s--", color=color, alpha=0.7, label=f"{est} p95")
    if not numeric:
        ax.set_xticks(xs, [str(v) for v in values])
    ax.set_xlabel(AXIS_LABELS.get(key, key))
    ax.set_ylabel("position error [m]")
    ax.set_title(f"position error vs {key} (steps of all jobs pooled)")
    ax.grid(alpha=0.3)
    legend(ax, fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def intervals(mask):
    """[(first, last)] index runs where mask is true."""
    out, k, n = [], 0, len(mask)
    while k < n:
        if mask[k]:
            j = k
            while j + 1 < n and mask[j + 1]:
                j += 1
            out.append((k, j))
            k = j + 1
        else:
            k += 1
    return out


def plot_trajectory(path, job_id, steps):
    time_s = steps.get("time_s")
    true_xy = steps.get("true_xy")
    fig, axes = plt.subplots(4, 1, figsize=(8, 11.5),
                             gridspec_kw={"height_ratios": [3, 3, 3, 1.2]})
    ax = axes[0]
    if true_xy is not None:
        ax.plot(true_xy[:, 0], true_xy[:, 1], "k-", lw=2, label="true")
    for est, (x, y, _) in steps["xy"].items():
        ax.plot(x, y, ".", ms=3, label=est)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{job_id}: true and tracked position (top view)")
    ax.grid(alpha=0.3)
    legend(ax, fontsize=8)

    ax = axes[1]
    shade_los(ax, time_s, steps.get("los"))
    for est, (_, _, err) in steps["xy"].items():
        n = min(len(err), len(time_s)) if time_s is not None else len(err)
        t = time_s[:n] if time_s is not None else np.arange(n)
        ax.plot(t, err[:n], "-", lw=1, label=est)
    if not steps["xy"]:
        ax.text(0.5, 0.5, "no position estimates (tracker off)", transform=ax.transAxes,
                ha="center")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("position error [m]")
    ax.grid(alpha=0.3)
    legend(ax, fontsize=8, loc="upper right")

    ax = axes[2]
    shade_los(ax, time_s, steps.get("los"))
    if time_s is not None and steps.get("true_heading_deg") is not None:
        ax.plot(time_s, steps["true_heading_deg"], "k-", lw=2, label="true heading")
    for est, h in steps.get("heading_est", {}).items():
        ax.plot(time_s[: len(h)], h, ".", ms=3, label=est)
    if not steps.get("heading_est"):
        ax.text(0.5, 0.9, "no orientation estimator in this run", transform=ax.transAxes,
                ha="center", fontsize=9)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("heading [deg]")
    ax.grid(alpha=0.3)
    legend(ax, fontsize=8, loc="lower right")

    # LOS per array: a bar where the array has no LOS path.
    ax = axes[3]
    los = steps.get("los")
    if los is not None and time_s is not None:
        n = min(len(time_s), len(los))
        dt = time_s[1] - time_s[0] if n > 1 else 0.01
        for a, name in enumerate(ARRAYS[: los.shape[1]]):
            spans = [(time_s[k] - dt / 2, (j - k + 1) * dt) for k, j in intervals(~los[:n, a])]
            ax.broken_barh(spans, (a - 0.4, 0.8), color="tab:red", alpha=0.7)
        ax.set_yticks(range(len(ARRAYS)), ARRAYS)
        ax.set_xlim(axes[1].get_xlim())
        ax.set_title("LOS blocked (per array)", fontsize=9)
    else:
        ax.text(0.5, 0.5, "no LOS records", transform=ax.transAxes, ha="center")
        ax.set_yticks([])
    ax.set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("dir")
    parser.add_argument("--trajectory", help="job id of the time-series plot")
    args = parser.parse_args()
    root = os.path.abspath(args.dir)
    axes, jobs = load_jobs(root)
    is_sweep = not os.path.exists(os.path.join(root, "summary.json"))
    finished = [j for j in jobs if j.get("status") in ("done", "stopped")]

    steps = {}
    for j in finished:
        steps[j["id"]] = load_steps(j["result_dir"])
    # Every estimator that ran somewhere: in the records or in a summary.
    estimators = {e for s in steps.values() for e in s["position"]}
    orient = {e for s in steps.values() for e in s["orientation"]}
    for j in finished:
        estimators |= set((j.get("summary") or {}).get("position_error_m") or {})
        orient |= set((j.get("summary") or {}).get("orientation_error_deg") or {})
    estimators = ordered(estimators, ESTIMATOR_ORDER)
    orient = ordered(orient, ORIENTATION_ORDER)

    # Swept axes (sweep.json), else any standard key with more than one value.
    if not axes:
        axes = [k for k in STANDARD_AXES
                if len({str(j.get("config", {}).get(k)) for j in jobs}) > 1]
    table_axes = axes if axes else (STANDARD_AXES if not is_sweep else [])

    staging = os.path.join(root, ".report.partial")
    shutil.rmtree(staging, ignore_errors=True)
    os.makedirs(staging)
    plots = []

    pooled = {e: np.concatenate([s["position"][e] for s in steps.values() if e in s["position"]])
              for e in estimators if any(e in s["position"] for s in steps.values())}
    def pooled_bound(kind):
        parts = [s["bound"][kind] for s in steps.values() if kind in s.get("bound", {})]
        return np.concatenate(parts) if parts else None

    if pooled:
        lbs = [load_lb(j["result_dir"]) for j in finished]
        lbs = [v for v in lbs if v is not None]
        plot_cdf(os.path.join(staging, "cdf_position_error.png"), pooled, "position error [m]",
                 "position error CDF" + (f" ({len(finished)} jobs pooled)" if is_sweep else ""),
                 bound=pooled_bound("position"), lb=np.concatenate(lbs) if lbs else None)
        plots.append(("Position error CDF", "cdf_position_error.png"))
    pooled_o = {e: np.concatenate([s["orientation"][e] for s in steps.values()
                                   if e in s["orientation"]])
                for e in orient if any(e in s["orientation"] for s in steps.values())}
    if pooled_o:
        plot_cdf(os.path.join(staging, "cdf_orientation_error.png"), pooled_o,
                 "orientation error [deg]", "orientation error CDF",
                 bound=pooled_bound("orientation"))
        plots.append(("Orientation error CDF", "cdf_orientation_error.png"))

    per_axis = {}
    for key in axes:
        values = sorted({j["config"].get(key) for j in finished if key in j.get("config", {})},
                        key=lambda v: (not isinstance(v, (int, float)), v if isinstance(
                            v, (int, float)) else str(v)))
        stats = {}
        for v in values:
            members = [j for j in finished if j["config"].get(key) == v]
            stats[v] = {"jobs": len(members)}
            for e in estimators:
                data = [steps[j["id"]]["position"][e] for j in members
                        if e in steps[j["id"]]["position"]]
                stats[v][e] = percentiles(np.concatenate(data)) if data else None
            for e in orient:
                data = [steps[j["id"]]["orientation"][e] for j in members
                        if e in steps[j["id"]]["orientation"]]
                stats[v]["orientation." + e] = percentiles(np.concatenate(data)) if data else None
        per_axis[key] = (values, stats)
        # The seed is a replication axis: a table, not a trend plot.
        if len(values) >= 2 and estimators and key != "run.seed":
            name = f"error_vs_{key.split('.')[-1]}.png"
            plot_vs_axis(os.path.join(staging, name), key, values, stats, estimators)
            plots.append((f"Position error vs {key}", name))

    chosen = None
    if args.trajectory:
        chosen = next((j for j in finished if j["id"] == args.trajectory), None)
        if chosen is None:
            sys.exit(f"report.py: --trajectory {args.trajectory}: no finished job of that id")
    elif finished:
        chosen = finished[0]
    if chosen is not None:
        plot_trajectory(os.path.join(staging, "trajectory.png"), chosen["id"],
                        steps[chosen["id"]])
        plots.append((f"Trajectory {chosen['id']} (time series)", "trajectory.png"))

    # --- report.md ---
    md = [f"# Report: {os.path.basename(root)}\n"]
    md.append(f"Written by `cosim report` (scripts/report.py). Per-step errors from "
              f"{', '.join(sorted({s['source'] for s in steps.values()})) or 'no records'}.\n")
    prov = provenance_lines(finished or jobs)
    md.append("\nProvenance (the build that wrote the results, from summary.json):\n\n" +
              "".join(f"- {line}\n" for line in prov))
    if len(prov) > 1:
        md.append("\nThe results come from more than one build.\n")
    md.append("\n")
    counts = {}
    for j in jobs:
        counts[j.get("status", "?")] = counts.get(j.get("status", "?"), 0) + 1
    if is_sweep:
        md.append("Jobs: " + ", ".join(f"{n} {s}" for s, n in sorted(counts.items())) +
                  f" (of {len(jobs)}). Swept axes: " +
                  (", ".join(f"`{a}`" for a in axes) if axes else "none") + ".\n")
    if pooled or pooled_o:
        md.append("\n## All jobs pooled\n\n")
        md.append("Percentiles over every step of every finished job (the CDFs below).\n\n")
        rows = []
        for e, v in pooled.items():
            p = percentiles(v)
            rows.append([f"{e} position [m]", len(v), fmt(p["p50"]), fmt(p["p80"]),
                         fmt(p["p95"]), fmt(p["mean"])])
        for e, v in pooled_o.items():
            p = percentiles(v)
            rows.append([f"{e} orientation [deg]", len(v), fmt(p["p50"]), fmt(p["p80"]),
                         fmt(p["p95"]), fmt(p["mean"])])
        for kind, unit in (("position", "m"), ("orientation", "deg")):
            b = pooled_bound(kind)
            if b is not None and len(b) > 0:
                p = percentiles(b)
                rows.append([f"Cramer-Rao bound {kind} [{unit}]", len(b), f"{p['p50']:.3g}",
                             f"{p['p80']:.3g}", f"{p['p95']:.3g}", f"{p['mean']:.3g}"])
        md.append(md_table(["estimator", "steps", "p50", "p80", "p95", "mean"], rows))
        bp, bo = pooled_bound("position"), pooled_bound("orientation")
        if bp is not None and len(bp) > 0:
            md.append("\nEfficiency (error p50 over the bound's p50; docs/crlb.md): " + ", ".join(
                [f"{e} {np.percentile(v, 50) / np.percentile(bp, 50):.3g}"
                 for e, v in pooled.items()] +
                ([f"{e} heading {np.percentile(v, 50) / np.percentile(bo, 50):.3g}"
                  for e, v in pooled_o.items()] if bo is not None and len(bo) > 0 else [])) +
                ".\n")
    md.append("\n## Metrics per job\n\n")
    md.append("Position errors [m] (p50 / p95 over the steps with a fix; in brackets the share of "
              "steps with an output), from summary.json.\n\n")
    header = ["job", "status"] + [f"`{k}`" for k in table_axes] + ["mean speed [km/h]"]
    header += [f"{e} p50 / p95" for e in estimators]
    header += [f"{e} [deg] p50 / p95" for e in orient]
    header += ["no LOS (all arrays)", "track losses"]
    rows = []
    for j in jobs:
        s = j.get("summary", {})
        row = [j["id"], j.get("status", "?")]
        row += [fmt_value(j.get("config", {}).get(k)) for k in table_axes]
        speed = j.get("ego_speed_mean_kmh")
        if speed is None and "time_s" in steps.get(j["id"], {}):
            ego = read_csv(os.path.join(j["result_dir"], "ego.csv"))
            speed = float(np.mean([float(r["speed_mps"]) for r in ego])) * 3.6 if ego else None
        row.append(fmt(speed, 1))
        for e in estimators:
            row.append(f"{fmt(get(s, f'position_error_m.{e}.p50'))} / "
                       f"{fmt(get(s, f'position_error_m.{e}.p95'))}{availability(s, e)}")
        for e in orient:
            row.append(f"{fmt(get(s, f'orientation_error_deg.{e}.p50'))} / "
                       f"{fmt(get(s, f'orientation_error_deg.{e}.p95'))}{availability(s, e)}")
        row.append(fmt(get(s, "channel.los_blocked_fraction.all_arrays")))
        row.append(fmt(get(s, "track.losses")))
        rows.append(row)
    md.append(md_table(header, rows))

    for key in axes:
        values, stats = per_axis[key]
        if len(values) < 2:
            continue  # one value: nothing to compare
        md.append(f"\n## Per value of `{key}`\n\n")
        md.append("Percentiles of the errors pooled over the steps of all finished jobs with "
                  "this value (p50 / p80 / p95).\n\n")
        # Pooling needs per-step errors: an estimator whose records hold only its summary (the
        # EKF's heading, the road direction) is left out here; its per-job figures are above.
        pooled_orient = [e for e in orient if any(stats[v].get("orientation." + e) for v in values)]
        summary_only = [e for e in orient if e not in pooled_orient]
        if summary_only:
            md.append("Heading estimators without per-step records (per-job figures in the table "
                      "above): " + ", ".join(summary_only) + ".\n\n")
        header = [f"`{key}`", "jobs"] + [f"{e} [m]" for e in estimators]
        header += [f"{e} [deg]" for e in pooled_orient]
        rows = []
        for v in values:
            row = [fmt_value(v), stats[v]["jobs"]]
            for e in estimators:
                p = stats[v].get(e)
                row.append(f"{fmt(p['p50'])} / {fmt(p['p80'])} / {fmt(p['p95'])}" if p else "-")
            for e in pooled_orient:
                p = stats[v].get("orientation." + e)
                row.append(f"{fmt(p['p50'])} / {fmt(p['p80'])} / {fmt(p['p95'])}" if p else "-")
            rows.append(row)
        md.append(md_table(header, rows))

    problems = [j for j in jobs if j.get("status") not in ("done",)]
    if problems:
        md.append("\n## Jobs not done\n\n")
        md.append(md_table(["job", "status", "reason"],
                           [[j["id"], j.get("status", "?"),
                             (j.get("message") or "").replace("|", "/")] for j in problems]))

    md.append("\n## Plots\n\n")
    if not plots:
        md.append("No plots: no finished job has records.\n")
    for title, name in plots:
        md.append(f"### {title}\n\n![{title}](report/{name})\n\n")
    if chosen is not None:
        md.append("Shaded in the time series: no LOS path at any of the four arrays (red), "
                  "LOS at some arrays only (yellow); the bottom strip shows, per array, when "
                  "it has no LOS path.\n")

    final_dir = os.path.join(root, "report")
    shutil.rmtree(final_dir, ignore_errors=True)
    os.replace(staging, final_dir)
    tmp = os.path.join(root, "report.md.tmp")
    with open(tmp, "w") as f:
        f.write("".join(md))
    os.replace(tmp, os.path.join(root, "report.md"))
    for line in prov:
        print(f"cosim report: provenance: {line}")
    print(f"cosim report: {os.path.join(root, 'report.md')} ({len(plots)} plots in "
          f"{final_dir})")


if __name__ == "__main__":
    main()
