# SPDX-License-Identifier: MIT
import csv
import math

import numpy as np
import pytest

import lighthill as lh


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def check_equal(s, rows):
    assert len(rows) == len(s["status"])
    for i, row in enumerate(rows):
        for k in lh.SWEEP_COLUMNS:
            v = s[k][i]
            if k == "status":
                assert v == row[k]
            elif k == "torque_limited":  # a bool; False where the CSV's field is empty
                assert isinstance(v, np.bool_) and v == (row[k] == "1"), (i, k, v, row[k])
            elif row[k] == "":
                assert math.isnan(v), (i, k, v)
            else:
                assert v == float(row[k]), (i, k, v, row[k])


def test_sweep_equals_cli_csv(model, cli, tmp_path):
    out = tmp_path / "s.csv"
    cli("sweep", "--out", out, "--freq", "0.8,1.2", "--amp", "25,35", "--waves", "0.5",
        "--turn", "0", "--duration", 2, "--stop-distance", 0.8, "--quiet", "--threads", 2)
    s = lh.sweep(model, freq=[0.8, 1.2], amp_deg=[25, 35], waves=[0.5], turn=[0.0],
                 duration=2.0, stop_distance=0.8, threads=2)
    assert list(s) == list(lh.SWEEP_COLUMNS)
    assert s["freq_hz"].tolist() == [0.8, 0.8, 1.2, 1.2]  # freq outermost
    assert s["amp_deg"].tolist() == [25, 35, 25, 35]
    check_equal(s, read_csv(out))
    assert np.all(np.isnan(s["radius_m"]))  # turn == 0: the CSV leaves it empty


def test_sweep_turning_and_divergence(model, stiff_fluid_model, cli, tmp_path):
    out = tmp_path / "t.csv"
    cli("sweep", "--out", out, "--freq", "1", "--amp", "30", "--waves", "0.5", "--turn", "0,0.3",
        "--duration", 4, "--stop-distance", 0, "--quiet", "--threads", 1)
    s = lh.sweep(model, freq=1.0, amp_deg=30, waves=0.5, turn=[0, 0.3], duration=4.0,
                 stop_distance=0, threads=1)
    check_equal(s, read_csv(out))
    assert math.isnan(s["radius_m"][0]) and s["radius_m"][1] > 0
    d = lh.sweep(stiff_fluid_model, freq=1.0, amp_deg=25, waves=0.5, dt=5e-3, duration=2.0)
    assert d["status"].tolist() == ["diverged"] and math.isnan(d["speed_mps"][0])
    assert d["torque_limited"].dtype == bool and not d["torque_limited"][0]  # no result
    assert math.isnan(d["max_motor_torque_nm"][0])


def test_sweep_bad_input(model):
    with pytest.raises(lh.GaitError):
        lh.sweep(model, freq=[1.0, -1.0], amp_deg=25, waves=0.5, duration=1.0)
    with pytest.raises(lh.GaitError):
        lh.sweep(model, freq=1.0, amp_deg=25, waves=0.5, duration=1.0, dt=1e-2)
    with pytest.raises(ValueError):
        lh.sweep(model, freq=[1.0, float("nan")], amp_deg=25, waves=0.5, duration=1.0)
    with pytest.raises(ValueError):
        lh.sweep(model, freq=[], amp_deg=25, waves=0.5, duration=1.0)
    with pytest.raises(ValueError):
        lh.sweep(model, freq=[[1.0]], amp_deg=25, waves=0.5, duration=1.0)
    with pytest.raises(TypeError):
        lh.sweep(model, freq="1.0", amp_deg=25, waves=0.5, duration=1.0)
    with pytest.raises(TypeError):
        lh.sweep(model, freq=1.0, amp_deg=25, waves=0.5, duration=1.0, threads=1.5)
    with pytest.raises(ValueError):
        lh.sweep(model, freq=1.0, amp_deg=25, waves=0.5, duration=1.0, threads=0)


def test_sweep_pandas(model):
    pd = pytest.importorskip("pandas")
    f = lh.sweep(model, freq=1.0, amp_deg=25, waves=0.5, duration=1.0, as_frame=True)
    assert isinstance(f, pd.DataFrame) and list(f.columns) == list(lh.SWEEP_COLUMNS)


def test_sweep_rows(model):
    s = lh.sweep(model, freq=1.0, amp_deg=[25, 30], waves=0.5, duration=1.5)
    rows = s.rows()
    assert len(rows) == 2 and rows[1]["amp_deg"] == 30 and rows[0]["status"] == "ok"


def test_sweep_grid_cap(model):
    """At most 1e7 gaits (lh_sweep_size_check, the CLI's cap), refused before the grid is built."""
    with pytest.raises(lh.OptionError, match=r"sweep: the grid \(2000 x 100 x 100 x 1\) has "
                                             r"20000000 gaits: too many \(at most 10000000\)"):
        lh.sweep(model, freq=np.linspace(0.1, 2, 2000), amp_deg=np.linspace(1, 50, 100),
                 waves=np.linspace(0.1, 2, 100))
