#!/usr/bin/env python3
"""Grid over the ER parameters: runs `cosim trace --compare` per point, prints one row each.

usage: fit_grid.py COSIM CONFIG DIR EVERY [key=v1,v2 ...]   (the product of the lists)
"""
import itertools, subprocess, sys

cosim, config, folder, every = sys.argv[1:5]
axes = [(k, v.split(",")) for k, v in (a.split("=", 1) for a in sys.argv[5:])]
print(",".join([k for k, _ in axes] + ["n10", "n20", "second_db", "rms_ns", "az_deg"]))
for values in itertools.product(*[v for _, v in axes]):
    cmd = [cosim, "trace", "--config", config, "--compare", folder, "--every", every]
    for (k, _), v in zip(axes, values):
        cmd += ["--set", f"{k}={v}"]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    ours = [line.split("|")[2].strip() for line in out.splitlines()[2:7]]
    print(",".join(list(values) + ours), flush=True)
