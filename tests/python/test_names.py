# SPDX-License-Identifier: MIT
"""One name per quantity (docs/python.md, The names of the results; docs/file-formats.md, The
names of one quantity across outputs): the 2.0 names of swim, sweep, optimize and lateral equal
the CLI's, the 1.x names still answer (Python: with a DeprecationWarning; the CLI's JSON: both
keys, one value), booleans are booleans, observe() has every field of lhObs."""
import csv
import glob
import json
import math
import os
import re
import warnings

import numpy as np
import pytest

import lighthill as lh

# swim: the 1.x key -> its 2.0 key (in Python and in `lighthill swim --json`)
SWIM_RENAMED = {"speed": "speed_mps", "speed_head": "speed_head_mps",
                "max_motor_torque": "max_motor_torque_nm", "radius": "radius_m",
                "t_end": "t_end_s", "dt": "dt_s", "duration": "duration_s",
                "torque_limited": "exceeds_torque_limit"}
GROUPS = {"thrust": ("thrust_%s_n", ("reactive", "caudal", "lateral", "axial")),
          "power": ("power_%s_w", ("motor", "motor_positive", "drag", "caudal", "spring"))}


def same(a, b):
    """Exact equality, JSON null standing for NaN (or None)."""
    if b is None:
        return a is None or math.isnan(a)
    return a == b


def test_swim_json_has_both_names(cli):
    """`swim --json` has the 2.0 key beside each 1.x key, with the same value (null alike)."""
    for args in (("--duration", 3), ("--duration", 0.5), ("--duration", 4, "--turn", 0.2)):
        j = json.loads(cli("swim", "--json", "--quiet", *args))
        for old, new in SWIM_RENAMED.items():
            assert old in j and new in j and j[new] == j[old], (args, old, new)
        assert j["torque_limit_nm"] == j["torque_limit"] == 0.57
        for old, (fmt, names) in GROUPS.items():
            assert set(j[old]) == set(names)
            for k in names:
                assert j[fmt % k] == j[old][k], (args, fmt % k)


@pytest.mark.parametrize("duration,turn", [(3.0, 0.0), (4.0, 0.2), (0.5, 0.0)])
def test_swim_new_and_old_names(model, cli, duration, turn):
    """Python's swim() has the 2.0 keys only, each the CLI's value; each 1.x name answers the
    same value with a DeprecationWarning (r[old], r.old, r.get(old)); "short" runs too."""
    j = json.loads(cli("swim", "--json", "--quiet", "--duration", duration, "--turn", turn))
    r = lh.swim(model, lh.Gait(turn=turn), duration=duration)
    assert isinstance(r, lh.SwimResult) and r.status == j["status"]
    for k in r:
        assert k in j, k  # every Python key is a key of the JSON
        if k in ("gait", "direction"):
            continue
        assert same(r[k], j[k]), (k, r[k], j[k])
    assert all(same(a, b) for a, b in zip(r.direction, j["direction"]))
    assert isinstance(r.exceeds_torque_limit, bool) or r.status == "short"
    for old, new in list(SWIM_RENAMED.items()) + [(g, None) for g in GROUPS]:
        assert old not in r  # not among the keys (iteration, dict(r), pandas: the new names)
        for get in (lambda: r[old], lambda: getattr(r, old), lambda: r.get(old)):
            with pytest.warns(DeprecationWarning, match="'%s' is deprecated" % old):
                v = get()
            if new is None:
                fmt, names = GROUPS[old]
                assert v == {k: r[fmt % k] for k in names} or r.status == "short"
                assert all(same(v[k], j[old][k]) for k in names)
            else:
                assert same(v, j[old]) and (v is r[new] or same(v, r[new])), old
    with warnings.catch_warnings():  # the new names never warn
        warnings.simplefilter("error")
        for k in SWIM_RENAMED.values():
            getattr(r, k)
    with pytest.raises(KeyError):
        r["no_such_key"]
    with pytest.raises(AttributeError):
        r.no_such_key
    assert r.get("no_such_key", 7) == 7


def test_swim_3d_pose_as_cli(root, cli):
    """A 3-D model's swim() has the JSON's final depth, attitude and quaternion, to the bit."""
    path = root + "/models/eel3d.json"
    j = json.loads(cli("swim", "--json", "--quiet", "--duration", 2, "--model", path))
    r = lh.swim(lh.Model.load(path), duration=2)
    assert r.z == j["z"] and r.pitch == j["pitch"] and r.roll == j["roll"]
    assert r.quat.tolist() == j["quat"] and set(r) <= set(j)
    assert "z" not in lh.swim(lh.Model.amphibot3(), duration=0.5)


def test_swim_short_run_names(model):
    r = lh.swim(model, duration=0.5)
    assert r.status == "short" and r.exceeds_torque_limit is None
    with pytest.warns(DeprecationWarning):
        assert r.torque_limited is None


def test_sweep_torque_limited_is_bool(model, cli, tmp_path):
    """sweep()'s torque_limited is a bool column (the CSV's 0/1), also as exceeds_torque_limit
    (no warning: the JSON's name of the column); the CSV's header keeps its names; `sweep
    --json`'s fastest row has both keys, booleans."""
    out = tmp_path / "s.csv"
    j = json.loads(cli("sweep", "--out", out, "--freq", "0.4,1", "--amp", "10,45", "--waves", "0.5",
                       "--duration", 3, "--stop-distance", 0, "--quiet", "--json",
                       "--threads", 1))
    s = lh.sweep(model, freq=[0.4, 1.0], amp_deg=[10, 45], waves=[0.5], duration=3.0,
                 stop_distance=0, threads=1)
    with open(out) as f:
        rows = list(csv.DictReader(f))
        f.seek(0)
        assert f.readline().strip().split(",") == list(lh.SWEEP_COLUMNS)  # not renamed
    t = s["torque_limited"]
    assert t.dtype == bool and t.tolist() == [r["torque_limited"] == "1" for r in rows]
    assert t.any() and not t.all()  # 1 Hz, 10 deg stays under the 0.57 N m, the others not
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert s.exceeds_torque_limit is t and s["exceeds_torque_limit"] is t
    assert "exceeds_torque_limit" not in s and list(s) == list(lh.SWEEP_COLUMNS)
    f = j["fastest"]
    assert isinstance(f["torque_limited"], bool)
    assert f["exceeds_torque_limit"] == f["torque_limited"]
    i = int(np.argmax(s["speed_mps"]))
    assert f["torque_limited"] == bool(t[i]) and f["speed_mps"] == s["speed_mps"][i]


def test_optimize_booleans(model, cli):
    """optimize(): best's torque_limited and exceeds_torque_limit are bools equal to `--json`'s,
    the history's torque_limited and feasible bool columns."""
    if not lh._lib.lh_optimize_available():
        pytest.skip("built without NLopt")
    kw = dict(freq=1.0, waves=0.5, amp_deg=(10, 40), duration=3.0, stop_distance=0, evals=8,
              design=4, starts=1)
    js = json.loads(cli("optimize", "--freq", "1", "--waves", "0.5", "--amp", "10:40",
                        "--duration", "3", "--stop-distance", "0", "--evals", "8", "--design",
                        "4", "--starts", "1", "--json", "--quiet"))
    r = lh.optimize(model, **kw)
    for k in ("torque_limited", "exceeds_torque_limit", "feasible"):
        assert type(r.best[k]) is bool and r.best[k] == js["best"][k], k
    assert r.history["torque_limited"].dtype == bool and r.history["feasible"].dtype == bool
    assert r.history.exceeds_torque_limit is r.history["torque_limited"]


def test_lateral_names(model, cli, tmp_path):
    """lateral()'s per-vertex arrays are named as the CLI's columns (arc_m, lat_max_m,
    lat_half_range_m); the 1.x names warn."""
    lat = lh.lateral(model, lh.Gait(), cycle=3)
    out = tmp_path / "lat.csv"
    cli("lateral", "--out", out, "--cycle", 3)
    with open(out) as f:
        rows = list(csv.DictReader(f))
    for k in ("arc_m", "lat_max_m", "lat_half_range_m"):
        assert [float(r[k]) for r in rows] == list(lat[k]), k
        with pytest.warns(DeprecationWarning, match="use '%s'" % k):
            assert lat[k[:-2]] is lat[k]
    assert "arc" not in lat


def test_gait_both_names_of_amp():
    """amp and amp_deg are one field: both is a ValueError naming both (also a TypeError, as
    1.x raised), in Gait() and in replace(); neither is the 25 deg default."""
    for make in (lambda: lh.Gait(amp=0.4, amp_deg=30), lambda: lh.Gait(0.8, 30, amp=0.4),
                 lambda: lh.Gait().replace(amp=0.4, amp_deg=30)):
        with pytest.raises(ValueError, match=r"amp \(rad\) and amp_deg \(deg\)") as e:
            make()
        assert isinstance(e.value, TypeError)
    assert lh.Gait(amp=0.4).amp == 0.4 and lh.Gait(amp_deg=30).amp_deg == 30
    assert lh.Gait(amp=None, amp_deg=None).amp_deg == 25.0


def _lhobs_fields(root):
    """The field names of the C struct lhObs, read from the public headers."""
    for path in sorted(glob.glob(os.path.join(root, "include", "lighthill", "*.h"))):
        with open(path) as f:
            text = re.sub(r"/\*.*?\*/", "", f.read(), flags=re.S)
        m = re.search(r"typedef\s+struct\s+(?:lhObs\s*)?\{([^}]*)\}\s*lhObs\s*;", text) or \
            re.search(r"struct\s+lhObs\s*\{([^}]*)\}\s*;", text)
        if m:
            decls = [d.strip() for d in m.group(1).split(";") if d.strip()]
            names = []
            for d in decls:
                for part in d.split(","):  # "double a, b[3]": a, b
                    mm = re.search(r"(\w+)\s*(?:\[[^\]]*\]\s*)*$", part.strip())
                    names.append(mm.group(1))
            return names
    raise AssertionError("no lhObs in include/lighthill/*.h")


def test_observe_has_every_lhobs_field(root, model):
    """observe() returns every field of the C struct lhObs (parsed from the header, so a field
    added there fails here until Python reports it) plus energy (kinetic + spring), and the
    ctypes mirror has the header's fields in its order."""
    fields = _lhobs_fields(root)
    assert "thrust_z" in fields and "saturated" in fields and "kinetic" in fields
    assert [k for k, _ in lh._lib.lhObs._fields_] == fields
    sim = lh.Simulation(model.with_saturation(True))
    sim.step(5e-4, 200)
    o = sim.observe()
    assert set(o) == set(fields) | {"energy"}
    assert o.impulse.shape == (3,) and o.thrust.shape == (4, 2) and o.thrust_z.shape == (4,)
    assert isinstance(o.saturated, int) and o.energy == o.kinetic + o.spring


def test_docs_name_every_key(root, model):
    """docs/python.md's table of the names lists every key of the results it covers."""
    with open(os.path.join(root, "docs", "python.md")) as f:
        text = f.read()
    m = re.search(r"## The names of the results\n(.*?)\n## ", text, flags=re.S)
    assert m, "docs/python.md: no section 'The names of the results'"
    documented = set(re.findall(r"`([a-z_0-9]+)`", m.group(1)))
    keys = set(lh.swim(model, duration=0.5)) | set(lh.SWEEP_COLUMNS_3D) | {"z", "pitch", "roll"}
    keys |= {"quat"}
    keys |= set(lh.lateral(lh.Model.load(root + "/models/eel3d.json"), cycle=1))
    keys |= set(lh.Simulation(model).observe())
    keys |= set(SWIM_RENAMED) | set(GROUPS) | {"exceeds_torque_limit", "feasible"}
    assert not keys - documented, sorted(keys - documented)
