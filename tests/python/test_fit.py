# SPDX-License-Identifier: MIT
"""lighthill.fit: the CLI's `fit --json` to the last digit (from a CSV path and from columns),
bad data and params refused with messages naming the line or row and the column."""
import csv
import json
import math
import warnings

import numpy as np
import pytest

import lighthill as lh

PARAMS = {"fluid.cd": (0.5, 5.0, 3.0), "fluid.cm": (0.2, 3.0)}
PARAMS_CLI = ["--param", "fluid.cd=0.5:5@3", "--param", "fluid.cm=0.2:3"]
HEADER = ("freq_hz,amp_deg,waves,turn,duration_s,speed_mps,sigma_speed_mps,max_motor_torque_nm,"
          "sigma_max_motor_torque_nm")


@pytest.fixture(scope="module")
def data(tmp_path_factory, cli):
    """4 gaits of 2 s measured by sweep at the model's values, +-1% off, with sigmas."""
    d = tmp_path_factory.mktemp("fit")
    sw = d / "sw.csv"
    cli("sweep", "--freq", "0.8,1.2", "--amp", "25,40", "--waves", "0.5", "--duration", "2",
        "--quiet", "--out", sw)
    with open(sw) as f:
        rows = list(csv.DictReader(f))
    path = d / "data.csv"
    with open(path, "w") as f:
        f.write("# a comment line\n" + HEADER + "\n")
        for i, r in enumerate(rows):
            s = (-1) ** i
            f.write("%s,%s,%s,%s,2,%.6g,0.005,%.6g,0.2\n" % (
                r["freq_hz"], r["amp_deg"], r["waves"], r["turn"],
                float(r["speed_mps"]) * (1 + 0.01 * s),
                float(r["max_motor_torque_nm"]) * (1 - 0.01 * s)))
    return path


def _same(a, b, what):
    if b is None:
        assert math.isnan(a), what
    else:
        assert a == b, (what, a, b)


def _equals_cli(r, js):
    assert r.names == [v["key"] for v in js["values"]]
    for i, v in enumerate(js["values"]):
        for k, name in (("value", "value"), ("se", "se"), ("start", "start"), ("lo", "lo"),
                        ("hi", "hi")):
            _same(r[name][i], v[k], (v["key"], k))
        assert r.at_bound[i] == v["at_bound"]
        assert r.params[v["key"]] == v["value"]
    for k in ("correlation", "covariance"):
        assert r[k].tolist() == js[k], k
    for k in ("chi2", "chi2_start", "chi2_reduced", "dof", "weighted", "rows", "measurements",
              "simulations", "evaluations", "jacobians", "converged", "info", "identifiable",
              "identifiability"):
        assert r[k] == js[k], (k, r[k], js[k])
    assert r.singular_values.tolist() == js["singular_values"]
    assert r.weakest_combination.tolist() == js["weakest_combination"]
    res = r.residuals
    assert len(res["freq_hz"]) == len(js["residuals"])
    for i, row in enumerate(js["residuals"]):
        for q, e in row.items():
            if q == "line":
                continue
            assert res[q][i] == e["measured"] and res["fitted_" + q][i] == e["fitted"], (i, q)
            assert res["residual_" + q][i] == e["residual"], (i, q)


def test_fit_equals_cli(model, cli, data):
    js = json.loads(cli("fit", "--data", data, *PARAMS_CLI, "--json", "--quiet"))
    assert js["converged"] and js["identifiable"] and js["weighted"]
    r = lh.fit(model, str(data), PARAMS, threads=2)
    _equals_cli(r, js)
    assert r.residuals["line"].tolist() == [row["line"] for row in js["residuals"]] == [3, 4, 5, 6]
    assert abs(r.params["fluid.cd"] - 1.75) < 3 * r.se[0]  # the model's C_d, within the noise
    assert r.correlation.shape == (2, 2) and r.correlation[0, 1] < 0


def test_fit_columns_equal_csv(model, data):
    with open(data) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    cols = {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}
    a = lh.fit(model, data, PARAMS)
    b = lh.fit(model, cols, PARAMS, threads=1)
    rec = np.array(list(zip(*cols.values())), dtype=[(k, float) for k in cols])
    c = lh.fit(model, rec, PARAMS)
    for r in (b, c):
        assert r.value.tolist() == a.value.tolist() and r.se.tolist() == a.se.tolist()
        assert r.covariance.tolist() == a.covariance.tolist() and r.chi2 == a.chi2
        assert r.residuals["line"] is None


def test_fit_not_identifiable_warns(model, data):
    # C_f and the perimeter enter only through C_1 = C_f rho_f P (docs/fit.md)
    with pytest.warns(RuntimeWarning, match="not identifiable.*fluid.cf.*segment.perimeter"):
        r = lh.fit(model, data, {"fluid.cf": (0.001, 0.03, 0.008),
                                 "segment.perimeter": (0.05, 0.5)}, max_sims=60)
    assert not r.identifiable and "fluid.cf" in r.identifiability


def _csv(tmp_path, text):
    p = tmp_path / "bad.csv"
    p.write_text(text)
    return p


G = "freq_hz,amp_deg,waves,turn"


@pytest.mark.parametrize("text,match", [
    ("freq_hz,amp_deg,turn,speed_mps\n1,25,0,0.3\n", "line 1: the column waves is missing"),
    (G + ",speed_mps\n1,25,0.5,0,0.3\n1,abc,0.5,0,0.3\n",
     r"line 3: column 2 \(amp_deg\): 'abc' is not a finite number"),
    (G + ",speed_mps\n1,25,0.5,0,nan\n", r"line 2: column 5 \(speed_mps\): 'nan'"),
    (G + ",thrust_caudal_n\n1,25,0.5,0,0.3\n",
     "line 1: column 5 'thrust_caudal_n': unknown column"),
    ("", "empty: no header line"),
    (G + ",speed_mps\n", "no measured rows"),
    (G + "\n1,25,0.5,0\n", "no measured column"),
    (G + ",speed_mps\n1,25,0.5,0\n", "line 2: too few fields"),
    (G + ",speed_mps,speed_mps\n1,25,0.5,0,0.3,0.3\n",
     "line 1: column 6 'speed_mps' is given twice"),
    (G + ",speed_mps,sigma_speed_mps\n1,25,0.5,0,0.3,0\n", "line 2: column sigma_speed_mps"),
    (G + ",sigma_speed_mps\n1,25,0.5,0,0.3\n", "sigma_speed_mps without a speed_mps column"),
])
def test_fit_bad_csv(model, tmp_path, text, match):
    p = _csv(tmp_path, text)
    with pytest.raises(ValueError, match=match) as e:
        lh.fit(model, p, {"fluid.cd": (1, 2)})
    assert str(p) in str(e.value)


def test_fit_bad_rows_and_params(model, tmp_path):
    p = _csv(tmp_path, "# c\n\n" + G + ",speed_mps\n1,200,0.5,0,0.3\n")
    with pytest.raises(lh.GaitError, match=r"bad.csv: line 4: .*amp"):
        lh.fit(model, p, {"fluid.cd": (1, 2)})
    p = _csv(tmp_path, G + ",radius_m\n1,25,0.5,0,0.3\n")
    with pytest.raises(lh.GaitError, match="line 2: radius_m is measured for a straight gait"):
        lh.fit(model, p, {"fluid.cd": (1, 2)})
    cols = {"freq_hz": [1, 1], "amp_deg": [25, 30], "waves": [0.5, 0.5], "turn": [0, 0],
            "speed_mps": [0.3, float("nan")]}
    with pytest.raises(ValueError, match="column speed_mps: row 2: nan is not a finite number"):
        lh.fit(model, cols, {"fluid.cd": (1, 2)})
    cols["speed_mps"] = [0.3]
    with pytest.raises(ValueError, match="column speed_mps has 1 rows, the others 2"):
        lh.fit(model, cols, {"fluid.cd": (1, 2)})
    cols["speed_mps"] = [0.3, 0.3]
    with pytest.raises(ValueError, match="column 'speed': unknown column"):
        lh.fit(model, dict(cols, speed=[1, 1]), {"fluid.cd": (1, 2)})
    with pytest.raises(TypeError, match="data: expected a CSV path"):
        lh.fit(model, 3, {"fluid.cd": (1, 2)})
    with pytest.raises(ValueError, match="params: nothing to fit"):
        lh.fit(model, cols, {})
    with pytest.raises(ValueError, match=r"params: fluid.cd: the range \(2, 1\) needs lo < hi"):
        lh.fit(model, cols, {"fluid.cd": (2, 1)})
    with pytest.raises(ValueError, match="params: fluid.cd: the start 3 is outside"):
        lh.fit(model, cols, {"fluid.cd": (1, 2, 3)})
    with pytest.raises(ValueError, match=r"params: fluid.cd: 1 is not \(lo, hi\)"):
        lh.fit(model, cols, {"fluid.cd": 1})
    with pytest.raises(ValueError, match="params: fluid.cd: hi: inf is not a finite number"):
        lh.fit(model, cols, {"fluid.cd": (1, float("inf"))})
    with pytest.raises(lh.ModelError, match="fluid.nothing"):
        lh.fit(model, cols, {"fluid.nothing": (1, 2)})
    with pytest.raises(ValueError, match="max_sims: 0 must be >= 1"):
        lh.fit(model, cols, {"fluid.cd": (1, 2)}, max_sims=0)
    with pytest.raises(ValueError, match=r"fd_step: 0.5 must be in \(0, 0.1\)"):
        lh.fit(model, cols, {"fluid.cd": (1, 2)}, fd_step=0.5)
    with pytest.raises(lh.OptionError, match="duration"):
        lh.fit(model, cols, {"fluid.cd": (1, 2)}, duration=-1)


def test_fit_budget_warns(model, data):
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        r = lh.fit(model, data, {"fluid.cd": (0.5, 5, 3)}, max_sims=8)
    assert not r.converged and "budget" in r.info and r.simulations == 8
    assert any("budget" in str(x.message) for x in w)


def test_fitplot_png(model, data, tmp_path):
    pytest.importorskip("matplotlib")
    Image = pytest.importorskip("PIL.Image")
    from lighthill import fitplot
    r = lh.fit(model, data, PARAMS)
    out = tmp_path / "fit.png"
    fitplot.plot(r, out)
    im = Image.open(out)
    im.load()
    assert im.format == "PNG" and im.size == (960, 600)  # 480 x 600 per measured quantity
    fitplot.plot(r, out, size=(500, 300))
    assert Image.open(out).size == (500, 300)
    with pytest.raises(ValueError, match="not a fit result"):
        fitplot.plot({"values": []}, out)


def test_fit_3d_columns_equal_cli(root, cli, tmp_path):
    """eel3d's pitch laws as data columns: the CLI's --json to the last digit, the columns in the
    residuals; a planar model refuses the column, naming it (docs/fit.md)."""
    m3 = root + "/models/eel3d.json"
    head = "freq_hz,amp_deg,waves,turn,duration_s,pitch_amp_deg,pitch_waves,pitch_offset_deg"
    p = tmp_path / "d3.csv"
    p.write_text(head + ",speed_mps\n1,20,1,0,2,10,1,0,0.28\n1.5,20,1,0,2,15,0.5,5,0.6\n")
    js = json.loads(cli("fit", "--model", m3, "--data", p, "--param", "fluid.cd=0.5:5@3",
                        "--json", "--quiet"))
    r = lh.fit(lh.Model.load(m3), str(p), {"fluid.cd": (0.5, 5.0, 3.0)})
    _equals_cli(r, js)
    assert r.residuals["pitch_amp_deg"].tolist() == [10, 15]
    assert list(r.residuals)[6:8] == ["pitch_amp_deg", "pitch_waves"]
    with pytest.raises(ValueError, match="d3.csv: line 1: column 6 'pitch_amp_deg': a pitch law, "
                                         "but the model amphibot3 has no pitch motor"):
        lh.fit(lh.Model.amphibot3(), str(p), {"fluid.cd": (0.5, 5.0)})
    with pytest.raises(ValueError, match="column 'roll_waves': a roll law, but the model eel3d"):
        lh.fit(lh.Model.load(m3), {"freq_hz": [1], "amp_deg": [20], "waves": [1], "turn": [0],
                                   "roll_waves": [0], "speed_mps": [0.3]}, {"fluid.cd": (0.5, 5)})
