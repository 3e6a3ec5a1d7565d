# SPDX-License-Identifier: MIT
import csv

import numpy as np
import pytest

import lighthill as lh


def test_lateral(model, cli, tmp_path):
    lat = lh.lateral(model, lh.Gait(), dt=5e-4, cycle=3)
    n = model.nmod + 2  # 8 segment origins and the tail tip
    assert lat.arc_m.shape == lat.lat_max_m.shape == lat.lat_half_range_m.shape == (n,)
    assert lat.arc_m[0] == 0 and lat.arc_m[-1] == pytest.approx(model.total_length)
    assert np.argmax(lat.lat_max_m) == n - 1  # largest at the tail
    assert lat.lat_max_m[-1] > 3 * lat.lat_max_m[0]  # grows toward the tail
    assert np.all(lat.lat_half_range_m <= lat.lat_max_m + 1e-15)
    assert np.hypot(*lat.dir) == pytest.approx(1.0)
    assert lat.samples == 2000 and lat.cycle == 3
    out = tmp_path / "lat.csv"  # the CLI prints what lh_lateral returns (%.17g: exact)
    cli("lateral", "--out", out, "--cycle", 3)
    with open(out) as f:
        rows = list(csv.DictReader(f))
    assert [float(r["lat_max_m"]) for r in rows] == list(lat.lat_max_m)
    assert [float(r["lat_half_range_m"]) for r in rows] == list(lat.lat_half_range_m)


def test_thrust_cycle(model, cli, tmp_path):
    th = lh.thrust_cycle(model, lh.Gait(), dt=5e-4, cycle=5)  # cruising by then
    ns = th.t.shape[0]
    assert th.thrust.shape == (ns, 4) and ns == 2000
    assert np.all(np.diff(th.t) > 0) and 5.0 < th.t[0] and th.t[-1] == pytest.approx(6.0)
    mean = th.mean
    caudal = mean[1]
    assert caudal > 0 and mean[3] < 0  # caudal thrust, axial drag
    assert abs(mean.sum()) < 0.05 * caudal  # cruising: the components balance
    out = tmp_path / "thr.csv"
    cli("thrust", "--out", out, "--cycle", 5, "--quiet")
    with open(out) as f:
        rows = list(csv.DictReader(f))
    cols = ("reactive_n", "caudal_n", "lateral_n", "axial_n")
    ref = np.array([[float(r[c]) for c in cols] for r in rows])
    assert ref.shape == th.thrust.shape
    assert np.array_equal(th.thrust, ref)  # the CLI prints what lh_thrust_cycle returns


def test_cycle_errors(model):
    with pytest.raises(lh.GaitError):
        lh.lateral(model, lh.Gait(), dt=1e-2)
    with pytest.raises(ValueError):
        lh.thrust_cycle(model, lh.Gait(), cycle=-1)
    with pytest.raises(TypeError):
        lh.thrust_cycle(model, lh.Gait(), cycle=1.5)
    with pytest.raises(TypeError):
        lh.lateral(model, "gait")


def test_cycle_limits_as_cli(model):
    """The CLI's limits of the cycle measurements (lh_cycle_check), before anything runs or is
    allocated: a cycle beyond 100000, a run of more than 1e9 steps, a cycle of more than 1e7
    steps (thrust_cycle(dt=1e-8) would allocate gigabytes)."""
    import time
    t0 = time.monotonic()
    with pytest.raises(lh.OptionError, match="cycle: 2147483648 is out of range 0..100000"):
        lh.lateral(model, cycle=2 ** 31)
    with pytest.raises(lh.OptionError, match="cycle: 100001"):
        lh.thrust_cycle(model, cycle=100001)
    with pytest.raises(lh.GaitError, match="dt: 1e-08 s gives 100000000 steps a cycle"):
        lh.thrust_cycle(model, dt=1e-8)
    with pytest.raises(lh.GaitError, match="steps a cycle"):
        lh.lateral(model, dt=1e-8)
    with pytest.raises(lh.OptionError, match="cycle: the run to the end of cycle 20000"):
        lh.lateral(model, dt=1e-5, cycle=20000)
    assert time.monotonic() - t0 < 5  # refused, not run
