# SPDX-License-Identifier: MIT
"""lighthill.optimize: the CLI's evaluations and best gait to the last digit, model values as
variables, bad problems refused."""
import csv
import json
import math
import os

import numpy as np
import pytest

import lighthill as lh

SMALL = dict(freq=1.0, waves=0.5, amp_deg=(10, 40), duration=4.0, stop_distance=0, evals=16,
             design=6, starts=2)
SMALL_CLI = ["--freq", "1", "--waves", "0.5", "--amp", "10:40", "--duration", "4",
             "--stop-distance", "0", "--evals", "16", "--design", "6", "--starts", "2"]


def test_optimize_equals_cli(model, cli, tmp_path):
    out = tmp_path / "o.csv"
    js = json.loads(cli("optimize", *SMALL_CLI, "--json", "--quiet", "--out", out))
    r = lh.optimize(model, **SMALL, threads=2)
    assert r.found and js["found"] and r.evaluations == js["evaluations"]
    assert r.variables == ["amp_deg"] and r.objective == "speed"
    for k, v in js["best"].items():
        if v is None:
            assert math.isnan(r.best[k]), k
        else:
            assert r.best[k] == v, (k, r.best[k], v)
    with open(out) as f:
        rows = list(csv.DictReader(f))
    h = r.history
    assert len(rows) == len(h["status"]) == r.evaluations
    for i, row in enumerate(rows):
        for k, text in row.items():
            v = h[k][i]
            if k == "status":
                assert v == text
            elif k in ("feasible", "torque_limited"):  # bools (False where the CSV is empty)
                assert isinstance(v, np.bool_) and v == (text == "1"), (i, k, v, text)
            elif text == "":
                assert math.isnan(v), (i, k)
            else:
                assert v == float(text), (i, k, v, text)
    assert r.best["max_motor_torque_nm"] <= model.torque_limit
    assert np.all(h["max_motor_torque_nm"][h["feasible"]] <= model.torque_limit)


def test_optimize_model_value(model):
    r = lh.optimize(model, freq=1.0, amp_deg=20, waves=0.5, params={"segment.length[7]": (0.1, 0.3)},
                    constraint=False, duration=3.0, stop_distance=0, evals=8, design=4, starts=1)
    assert r.found and r.variables == ["segment.length[7]"]
    x = r.history["segment.length[7]"]
    assert np.all((x >= 0.1) & (x <= 0.3)) and len(set(x.tolist())) > 1
    assert np.all(r.history["amp_deg"] == 20)
    fin = r.best["segment.length[7]"]
    again = lh.swim(model.with_values({"segment.length[7]": fin}),
                    lh.Gait(freq=1.0, amp_deg=20, waves=0.5), duration=3.0)
    assert again.speed_mps == r.best["speed_mps"]


def test_with_values(model):
    m = model.with_values({"segment.length[7]": 0.25, "fluid.cd": 2.0})
    assert json.loads(m.to_json())["segment"]["length"][7] == 0.25
    assert json.loads(m.to_json())["fluid"]["cd"] == 2.0
    assert json.loads(model.to_json())["fluid"]["cd"] == 1.75  # a copy
    with pytest.raises(lh.ModelError, match="segment.mass"):
        model.with_values({"segment.mass[2]": -1.0})
    with pytest.raises(lh.ModelError, match="no key"):
        model.with_values({"segment.nothing": 1.0})
    with pytest.raises(ValueError):
        model.with_values({"fluid.cd": float("inf")})


def test_optimize_bad_input(model):
    with pytest.raises(lh.GaitError, match="amp"):
        lh.optimize(model, amp_deg=(40, 10), freq=1, waves=0.5)
    with pytest.raises(lh.GaitError, match="nope"):
        lh.optimize(model, params={"nope.x": (0, 1)}, freq=1, waves=0.5, amp_deg=25)
    with pytest.raises(lh.GaitError, match="segment.mass"):
        lh.optimize(model, params={"segment.mass[0]": (-1, 1)}, freq=1, waves=0.5, amp_deg=25)
    with pytest.raises(ValueError):
        lh.optimize(model, objective="fast")
    with pytest.raises(ValueError):
        lh.optimize(model, freq=(0.5, float("nan")))
    with pytest.raises(ValueError):
        lh.optimize(model, evals=1)


def test_optimize_3d_equals_cli(cli, root, tmp_path):
    """objective="depth_rate" over laws={"pitch_offset_deg": (-3, 3)} on eel3d: the CLI's rows
    to the last digit (with vz_mps, pitch_mean_rad, roll_mean_rad); +3 deg dives; the 3-D
    objectives refused on a planar model, level without min_speed refused."""
    if not lh._lib.lh_optimize_available():
        pytest.skip("built without NLopt")
    eel = os.path.join(root, "models", "eel3d.json")
    out = tmp_path / "d.csv"
    cli("optimize", "--model", eel, "--pitch-offset", "-3:3", "--objective", "depth_rate",
        "--duration", "3", "--dt", "2e-3", "--stop-distance", "0", "--evals", "8", "--design",
        "4", "--starts", "1", "--quiet", "--out", out)
    m = lh.Model.load(eel)
    r = lh.optimize(m, objective="depth_rate", laws={"pitch_offset_deg": (-3, 3)}, duration=3.0,
                    dt=2e-3, stop_distance=0, evals=8, design=4, starts=1)
    assert r.found and r.variables == ["pitch_offset_deg"]
    assert abs(r.best["pitch_offset_deg"] - 3) < 1e-12  # (3 deg in rad and back)
    assert r.best["objective"] == r.best["vz_mps"] < 0
    with open(out) as f:
        rows = list(csv.DictReader(f))
    h = r.history
    assert len(rows) == len(h["status"])
    for i, row in enumerate(rows):
        for k, text in row.items():
            v = h[k][i]
            if k == "status":
                assert v == text
            elif k in ("feasible", "torque_limited"):
                assert v == (text == "1"), (i, k)
            elif text == "":
                assert math.isnan(v), (i, k)
            else:
                assert v == float(text), (i, k, v, text)
    with pytest.raises(lh.GaitError, match="plane"):
        lh.optimize(lh.Model.amphibot3(), objective="depth_rate", evals=4)
    with pytest.raises(ValueError, match="min_speed"):
        lh.optimize(m, objective="level", laws={"pitch_offset_deg": (-3, 3)}, evals=4)
