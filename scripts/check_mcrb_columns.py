#!/usr/bin/python3
"""A run's records before and after the misspecified bound's columns (issue 30 item 2):
tracking.csv must equal the old one once the 10 new columns are cut, and every group, dataset
and attribute of records.h5 the old one's (bit for bit) apart from the new group mcrb/ and the
provenance_* root attributes. Exit 0 when both hold.
    scripts/check_mcrb_columns.py OLD_RUN_DIR NEW_RUN_DIR"""
import csv
import sys

import h5py
import numpy as np


old, new = sys.argv[1], sys.argv[2]
NEW = ["lb_position_m", "mcrb_position_m"] + ["%s_delay_ns_%s" % (k, a) for k in ("lb", "mcrb")
                                               for a in ("front", "back", "right", "left")]
def rows(p):
    with open(p, newline="") as f:
        return [r for r in csv.reader(f)]
o, n = rows(old + "/tracking.csv"), rows(new + "/tracking.csv")
keep = [i for i, c in enumerate(n[0]) if c not in NEW]
assert [n[0][i] for i in range(len(n[0])) if i not in keep] == NEW, n[0]
cut = [[r[i] for i in keep] for r in n]
print("tracking.csv rows old/new:", len(o), len(n), "columns old/new:", len(o[0]), len(n[0]))
print("tracking.csv identical with the %d new columns cut:" % len(NEW), cut == o)
# The raw text too: the cut rows joined as the writer does.
otext = open(old + "/tracking.csv").read()
print("  text identical after the cut:", "\n".join(",".join(r) for r in cut) + "\n" == otext)
computed = [r for r in n[1:] if r[n[0].index("lb_position_m")] != "nan"]
print("  rows with a finite lb_position_m:", len(computed))
def walk(f):
    items = {}
    f.visititems(lambda name, obj: items.__setitem__(name, obj))
    return items
same = True
with h5py.File(old + "/records.h5") as a, h5py.File(new + "/records.h5") as b:
    ra = {k: a.attrs[k] for k in a.attrs if not k.startswith("provenance_")}
    rb = {k: b.attrs[k] for k in b.attrs if not k.startswith("provenance_")}
    same &= ra.keys() == rb.keys() and all(np.array_equal(ra[k], rb[k]) for k in ra)
    ia, ib = walk(a), walk(b)
    extra = sorted(set(ib) - set(ia))
    print("records.h5 new objects:", extra, "missing:", sorted(set(ia) - set(ib)))
    for k, x in ia.items():
        y = ib.get(k)
        if y is None or type(x) != type(y):
            same = False; print("differs", k); continue
        if dict(x.attrs).keys() != dict(y.attrs).keys() or not all(
                np.array_equal(x.attrs[t], y.attrs[t]) for t in x.attrs):
            same = False; print("attrs differ", k)
        if isinstance(x, h5py.Dataset) and (x.dtype != y.dtype or x.shape != y.shape or
                                            x[()].tobytes() != y[()].tobytes()):
            same = False; print("data differ", k)
    print("records.h5 every old object identical:", same)
    for k in extra:
        if isinstance(ib[k], h5py.Dataset):
            v = ib[k][()]
            print("  ", k, v.dtype, v.shape, "finite:", int(np.isfinite(v).sum()) if v.dtype.kind == "f" else int(v.sum()))
sys.exit(0 if same and cut == o else 1)
