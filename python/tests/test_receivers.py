"""Receivers written in Python in the closed loop."""
import json

import numpy as np
import pytest

import canyon_cosim as cc
from conftest import DEFAULT_INI, SHORT
from los_receiver import LosLeastSquares

# What a receiver's step() may read: the measurements, the odometry, time and step, and
# (evaluation mode only) the labelled true heading.
ALLOWED = {"step", "time_s", "measurements", "measurements_per_bs", "serving_bs",
           "odometry_speed_mps", "odometry_speed_sd_mps", "odometry_yaw_rate_radps",
           "evaluation_heading_rad"}
MEASUREMENT_FIELDS = {"step", "time_s", "arrays", "pilots", "delayed_pilots", "sqrt_tx_power",
                      "noise_variance_w"}


class Recorder:
    """Records what it is given; estimates nothing; initial access every step."""
    name = "recorder"

    def __init__(self, fail_at=None):
        self.fail_at = fail_at
        self.inputs = []
        self.facts = None

    def start(self, facts):
        self.facts = facts
        return None

    def step(self, inp):
        if inp.step == self.fail_at:
            raise ZeroDivisionError("planned failure")
        self.inputs.append({k: getattr(inp, k) for k in ("step", "time_s", "odometry_speed_mps")})
        self.attrs = {a for a in dir(inp) if not a.startswith("_")}
        self.mattrs = {a for a in dir(inp.measurements) if not a.startswith("_")}
        return None, None


def test_input_carries_no_truth(tmp_path):
    r = Recorder()
    cc.Simulation(DEFAULT_INI, set=SHORT, out=tmp_path / "a", receiver=r).run()
    assert r.attrs == ALLOWED
    assert r.mattrs == MEASUREMENT_FIELDS
    assert set(r.facts) == {"base_stations", "ego_arrays", "ego_array_height_m",
                            "ego_array_columns", "ego_array_rows", "radio", "dt_s",
                            "road_direction_rad", "orientation_mode"}
    assert len(r.inputs) == 10 and r.inputs[0]["odometry_speed_mps"] is None


def test_python_receiver_in_the_loop_with_ours_beside(tmp_path):
    rx = LosLeastSquares()
    sim = cc.Simulation(DEFAULT_INI, set=SHORT, out=tmp_path / "b", receiver=rx,
                        beside=["canyon"])
    steps = list(sim)
    summary = sim.finish()
    assert len(steps) == 10
    # Its fix is recorded as the receiver's pose (fused slot) with the same metrics as ours.
    est = steps[-1].estimates
    assert est["fused_valid"]
    err = np.linalg.norm(est["fused_xy_m"] - steps[-1].true_xy_m)
    assert err < 5.0
    assert "fused" in summary["position_error_m"]
    assert summary["timing_ms_per_step"]["python_receiver"] > 0
    ours = summary["beside"]["canyon"]
    assert "wls" in ours["position_error_m"] and "fmomp" in ours["timing_ms_per_step"]
    assert "python_receiver" not in ours["timing_ms_per_step"]
    table = cc.side_by_side(summary)
    assert "canyon" in table and "position fused p50" in table
    on_disk = json.loads((tmp_path / "b" / "summary.json").read_text())
    assert on_disk["beside"]["canyon"]["position_error_m"] == ours["position_error_m"]


def test_python_receiver_beside_ours(tmp_path):
    r = Recorder()
    summary = cc.Simulation(DEFAULT_INI, set=SHORT, out=tmp_path / "c", beside=[r]).run()
    assert len(r.inputs) == 10
    assert "recorder" in summary["beside"]
    assert summary["beside"]["recorder"]["track"]["no_fix_steps"] == 10


def test_raising_receiver_names_itself_and_the_step_and_keeps_records(tmp_path):
    r = Recorder(fail_at=None)
    sim = cc.Simulation(DEFAULT_INI, set=SHORT, out=tmp_path / "d", receiver=r)
    first = sim.step().step
    r.fail_at = first + 3
    with pytest.raises(cc.ReceiverError) as e:
        for _ in sim:
            pass
    msg = str(e.value)
    assert "'recorder'" in msg and ("step %d" % (first + 3)) in msg and "ZeroDivisionError" in msg
    summary = json.loads((tmp_path / "d" / "summary.json").read_text())
    assert summary["end"] == "receiver_failed" and summary["steps"] == 4
    (t,) = cc.records.load(tmp_path / "d" / "records.h5")
    assert t.num_steps == 4 and t.attrs["end"] == "receiver_failed"


def test_bad_estimates_are_an_error_naming_the_key(tmp_path):
    class Bad:
        def step(self, inp):
            return {"positon_m": (1, 2)}, None

    with pytest.raises(cc.ReceiverError) as e:
        cc.Simulation(DEFAULT_INI, set=SHORT, out=tmp_path / "e", receiver=Bad()).run()
    assert "positon_m" in str(e.value) and "'Bad'" in str(e.value)
