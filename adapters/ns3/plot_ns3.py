#!/usr/bin/env python3
"""Draws DIR/ns3.png from canyon-ns3's DIR/ns3_link.csv and DIR/ns3_snr_rb.csv (docs/ns3.md).

Per step the car is served by the array whose tracker's beams give the highest downlink SNR (the
receiver can measure that); the genie takes the best array and the best pair of true-path
directions. The rate is the Shannon bound over the resource blocks, not an NR throughput.
"""
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main(d):
    link = list(csv.DictReader(open(f"{d}/ns3_link.csv")))
    rb = list(csv.reader(open(f"{d}/ns3_snr_rb.csv")))
    header, rb = rb[0], rb[1:]
    nrb = len(header) - 4
    best = defaultdict(dict)  # step -> beams -> row of the best array (downlink)
    for r in link:
        if r["direction"] != "downlink":
            continue
        s, b = int(r["step"]), r["beams"]
        if b not in best[s] or float(r["snr_wideband_db"]) > float(best[s][b]["snr_wideband_db"]):
            best[s][b] = r
    steps = sorted(s for s in best if "tracker" in best[s] and "genie" in best[s])
    if not steps:
        sys.exit(f"{d}/ns3_link.csv: no step with both the tracker's and the genie's beams")
    t0 = float(best[steps[0]]["tracker"]["time_s"])
    t = np.array([float(best[s]["tracker"]["time_s"]) - t0 for s in steps])
    served = {(s, int(best[s]["tracker"]["array"])) for s in steps}
    snr_rb = {int(r[0]): np.array(r[4:], float) for r in rb
              if r[3] == "tracker" and (int(r[0]), int(r[2])) in served}
    grid = np.array([snr_rb[s] for s in steps])
    diff = np.array([abs(float(r["difference_db"])) for r in link])

    # Per array: how far the tracker's beams fall below the genie's (downlink, at f_c).
    gap = defaultdict(dict)
    for r in link:
        if r["direction"] == "downlink":
            gap[int(r["array"])].setdefault(int(r["step"]), {})[r["beams"]] = float(
                r["ns3_gain_fc_db"])

    fig, ax = plt.subplots(5, 1, figsize=(9, 13), sharex=True,
                           gridspec_kw={"height_ratios": [3, 2, 2, 2, 1.2]})
    f_mhz = (np.arange(nrb) - nrb // 2) * 1.44
    im = ax[0].imshow(grid.T, aspect="auto", origin="lower", cmap="viridis",
                      extent=[t[0], t[-1] + 0.01, f_mhz[0] - 0.72, f_mhz[-1] + 0.72])
    fig.colorbar(im, ax=ax[0], label="SNR per RB [dB]", pad=0.01)
    ax[0].set_ylabel("RB offset from f_c [MHz]")
    ax[0].set_title("ns-3 downlink, tracker's beams on the served array: SNR per resource block")
    for b, c in (("genie", "k"), ("tracker", "C1")):
        ax[1].plot(t, [float(best[s][b]["snr_wideband_db"]) for s in steps], c, lw=1.2,
                   label=f"{b}'s beams")
        ax[2].plot(t, [float(best[s][b]["shannon_bound_bps"]) * 1e-9 for s in steps], c,
                   lw=1.2, label=f"{b}'s beams")
    ax[1].set_ylabel("mean SNR over RBs [dB]")
    ax[1].legend(loc="lower left")
    ax[1].grid(alpha=0.3)
    ax[2].set_ylabel("Shannon bound [Gbit/s]")
    ax[2].set_title("sum over RBs of B_RB log2(1 + SNR): a bound, not an NR throughput", fontsize=9)
    ax[2].legend(loc="lower left")
    ax[2].grid(alpha=0.3)
    names = ["front", "back", "right", "left"]
    for a in sorted(gap):
        ss = sorted(k for k, v in gap[a].items() if "tracker" in v and "genie" in v)
        ax[3].plot([float(best[k]["tracker"]["time_s"]) - t0 if k in best else np.nan for k in ss],
                   [gap[a][k]["genie"] - gap[a][k]["tracker"] for k in ss], lw=1,
                   label=names[a] if a < 4 else str(a))
    ax[3].set_ylabel("genie - tracker\ngain at f_c [dB]")
    ax[3].set_title("each array with its own beams (the served array is the best one)", fontsize=9)
    ax[3].legend(loc="upper left", ncol=4, fontsize=8)
    ax[3].grid(alpha=0.3)
    ax[4].semilogy([float(r["time_s"]) - t0 for r in link], np.maximum(diff, 1e-12), ".",
                   ms=2)
    ax[4].axhline(0.01, color="r", lw=0.8, label="0.01 dB")
    ax[4].set_ylabel("|ns-3 - cosim|\nat f_c [dB]")
    ax[4].set_xlabel("time since the first step [s]")
    ax[4].legend(loc="upper right")
    fig.tight_layout()
    fig.savefig(f"{d}/ns3.png", dpi=110)
    print(f"wrote {d}/ns3.png")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot_ns3.py DIR (a canyon-ns3 output directory)")
    main(sys.argv[1])
