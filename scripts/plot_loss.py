#!/usr/bin/python3
"""Training curves of `cosim train`: plot_loss.py MODEL.loss.csv MODEL.loss.png

The CSV has the columns epoch,train_loss,val_loss,learning_rate,seconds[,round] (MSE in the
net's normalised target space). The PNG shows both losses (log scale), the round boundaries,
the best validation epoch and the learning rate. Written to a temporary name, then renamed.
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(argv):
    if len(argv) != 3:
        sys.stderr.write("usage: plot_loss.py MODEL.loss.csv OUT.png\n")
        return 2
    src, dst = argv[1], argv[2]
    try:
        with open(src, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        sys.stderr.write(f"plot_loss.py: cannot read {src}: {e}\n")
        return 1
    if not rows:
        sys.stderr.write(f"plot_loss.py: {src} holds no epoch\n")
        return 1
    try:
        epoch = [int(r["epoch"]) for r in rows]
        train = [float(r["train_loss"]) for r in rows]
        val = [float(r["val_loss"]) for r in rows]
        lr = [float(r["learning_rate"]) for r in rows]
    except (KeyError, ValueError) as e:
        sys.stderr.write(f"plot_loss.py: {src}: bad column or value ({e})\n")
        return 1
    rounds = [int(r.get("round", 1) or 1) for r in rows]
    best = min(range(len(val)), key=lambda i: val[i])

    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    ax.semilogy(epoch, train, label="train (noisy histories)", color="tab:blue", lw=1.2)
    ax.semilogy(epoch, val, label="validation", color="tab:orange", lw=1.2)
    for i in range(1, len(rounds)):
        if rounds[i] != rounds[i - 1]:  # own-history fine-tuning rounds (cosim train --rounds)
            ax.axvline(epoch[i] - 0.5, color="black", ls="--", lw=0.8)
            ax.text(epoch[i], max(train), f" round {rounds[i]}", fontsize=7, va="top")
    ax.axvline(epoch[best], color="gray", ls=":", lw=1)
    ax.annotate(f"lowest val {epoch[best]}: {val[best]:.3g}", (epoch[best], val[best]),
                textcoords="offset points", xytext=(5, 10), fontsize=8)
    ax.set_xlabel("epoch")
    ax.set_ylabel("MSE (normalised target)")
    ax.grid(True, which="both", alpha=0.3)
    ax2 = ax.twinx()
    ax2.plot(epoch, lr, color="tab:green", lw=0.8, ls="--", label="learning rate")
    ax2.set_ylabel("learning rate", color="tab:green")
    ax2.tick_params(axis="y", colors="tab:green")
    lines = ax.get_lines()[:2] + ax2.get_lines()
    ax.legend(lines, [line.get_label() for line in lines], fontsize=8, loc="upper right")
    ax.set_title(os.path.basename(src).replace(".loss.csv", ""), fontsize=10)
    fig.tight_layout()
    tmp = dst + ".tmp.png"
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, dst)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
