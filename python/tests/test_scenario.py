"""Loading scenarios, the truth and measurements as arrays, trace, records as cosim run's."""
import json
import math
import os
import subprocess

import h5py
import numpy as np
import pytest

import canyon_cosim as cc
from conftest import DEFAULT_INI, SHORT


def test_bad_key_raises_like_cosim_run(cosim_exe, tmp_path):
    with pytest.raises(cc.ConfigError) as e:
        cc.config_text(DEFAULT_INI, {"radio.num_streams": 0})
    msg = str(e.value)
    assert "radio.num_streams" in msg and "0" in msg
    p = subprocess.run([cosim_exe, "run", "--config", DEFAULT_INI, "--set", "radio.num_streams=0",
                        "--out", str(tmp_path / "x")], capture_output=True, text=True)
    assert p.returncode == 2
    assert msg in p.stderr  # the same message
    with pytest.raises(cc.ConfigError) as e:
        cc.config_text(DEFAULT_INI, ["no.such_key=1"])
    assert "no.such_key" in str(e.value)
    with pytest.raises(cc.ConfigError) as e:
        cc.config_text("/nonexistent/x.ini")
    assert "/nonexistent/x.ini" in str(e.value)
    assert not (tmp_path / "x").exists()


def test_trace_los_delay_is_distance_over_c():
    x, y, h = 100.0, -1.75, 0.1
    p = cc.trace(x, y, h, config=DEFAULT_INI)
    assert p["delay_s"].shape[0] == 4 and p["mask"].shape == p["delay_s"].shape
    bs = np.array([120.0, -21.0, 5.0])  # default.ini's BS
    front = np.array([x + 2.5 * math.cos(h), y + 2.5 * math.sin(h), 1.6])
    los = p["order"][0] == 0
    assert los.sum() == 1
    assert p["delay_s"][0][los][0] == pytest.approx(np.linalg.norm(front - bs) / 299792458.0,
                                                    rel=1e-9)
    assert np.all(np.isnan(p["delay_s"][~p["mask"]]))
    assert np.all(p["mask"].sum(axis=1) == p["count"])


def test_steps_truth_measurements_and_records_match_cosim_run(cosim_exe, tmp_path):
    sim = cc.Simulation(DEFAULT_INI, set=SHORT, out=tmp_path / "py")
    seen = []
    for s in sim:
        seen.append(s.step)
        assert s.true_xy_m.shape == (2,)
        paths = s.true_paths
        assert paths["delay_s"].shape[0] == 4
        m = s.measurements
        y = m.arrays[0].y_whitened
        assert y.dtype == np.complex128 and not y.flags.owndata and not y.flags.writeable
        assert y.shape == (m.arrays[0].num_streams,
                           m.arrays[0].num_measurements * m.arrays[0].num_pilots)
        est = s.estimates
        assert est["z"].shape[:2] == (4, est["z_detected"].shape[1])
    assert len(seen) == 10 and sim.end == "completed"
    summary = sim.finish()
    args = [cosim_exe, "run", "--config", DEFAULT_INI, "--out", str(tmp_path / "cli")]
    for k, v in SHORT.items():
        args += ["--set", "%s=%s" % (k, str(v).lower() if isinstance(v, bool) else v)]
    subprocess.run(args, check=True, capture_output=True)
    # Our receiver stepped from Python writes what cosim run writes, byte for byte.
    for f in ("config.ini", "ego.csv", "traffic.csv", "paths.csv", "radio.csv", "tracking.csv",
              "records.h5"):
        assert (tmp_path / "py" / f).read_bytes() == (tmp_path / "cli" / f).read_bytes(), f
    cli = json.loads((tmp_path / "cli" / "summary.json").read_text())

    def keys(j, prefix=""):
        out = set()
        for k, v in j.items():
            out.add(prefix + k)
            if isinstance(v, dict) and k != "timing_ms_per_step":
                out |= keys(v, prefix + k + "/")
        return out

    assert keys(summary) == keys(cli)
    assert json.loads((tmp_path / "py" / "summary.json").read_text()) == summary


def test_existing_output_is_not_overwritten(tmp_path):
    d = tmp_path / "mine"
    d.mkdir()
    (d / "notes.txt").write_text("keep")
    with pytest.raises(cc.ConfigError):
        cc.Simulation(DEFAULT_INI, set=SHORT, out=d)
    assert (d / "notes.txt").read_text() == "keep"


def test_records_loader(tmp_path):
    sim = cc.Simulation(DEFAULT_INI, set=SHORT, out=tmp_path / "r")
    sim.run()
    (t,) = cc.records.load(tmp_path / "r" / "records.h5")
    T = t.num_steps
    assert T == 10
    assert t.truth["true_xy_m"].shape == (T, 2)
    assert t.true_paths["mask"].sum(axis=2).tolist() == t.true_paths["count"].tolist()
    assert np.all(np.isnan(t.true_paths["delay_s"][~t.true_paths["mask"]]))
    assert t.estimates["z"].shape == (T, 4, t.attrs["num_paths"], 6)
    assert t.estimates["z_detected"].dtype == bool
    # The misspecified bound every metrics.mcrb_every_steps (default 10) steps: step 0 of 10.
    assert t.mcrb["computed"].tolist() == [1] + [0] * (T - 1)
    assert np.isfinite(t.mcrb["lb_position_m"][0]) and np.isnan(t.mcrb["lb_position_m"][1:]).all()
    assert t.mcrb["path_lb_delay_s"].shape == (T, 4)
    assert (t.mcrb["lb_position_m"][0] >= t.mcrb["mcrb_position_m"][0] > 0)
    with h5py.File(tmp_path / "r" / "records.h5") as f:
        assert np.array_equal(f["trajectories/0000/wls_xy_m"][:], t.estimates["wls_xy_m"])
    ds = cc.records.StepDataset(tmp_path / "r" / "records.h5")
    assert len(ds) == T
    x, y = ds[3]
    assert set(x) == {"z", "z_detected"} and set(y) == {"true_xy_m", "true_heading_rad"}
    if cc.records.HAVE_TORCH:
        import torch
        assert isinstance(ds, torch.utils.data.Dataset) and x["z"].dtype == torch.float32
        assert torch.equal(y["true_xy_m"], torch.as_tensor(t.truth["true_xy_m"][3],
                                                           dtype=torch.float32))
    n = cc.records.NumpyStepDataset(tmp_path / "r" / "records.h5")
    assert np.array_equal(n[3][1]["true_xy_m"], t.truth["true_xy_m"][3])
    with pytest.raises(ValueError):
        bad = tmp_path / "bad.h5"
        with h5py.File(bad, "w") as f:
            f.attrs["format"] = "other"
        cc.records.load(bad)
