# SPDX-License-Identifier: MIT
import json
import os
import subprocess
import sys

import numpy as np
import pytest

import lighthill as lh


def test_version_and_library():
    assert lh.__version__.startswith("2.")
    assert os.path.exists(lh.LIBRARY)
    assert issubclass(lh.ModelError, lh.LighthillError) and issubclass(lh.ModelError, ValueError)
    assert issubclass(lh.GaitError, ValueError) and issubclass(lh.LighthillError, RuntimeError)
    assert issubclass(lh.DivergedError, lh.LighthillError)


def test_struct_sizes_checked():
    from lighthill import _lib
    import ctypes
    for which, S in _lib._SIZEOF.items():
        assert _lib.lh_sizeof(which) == ctypes.sizeof(S), S.__name__


def test_import_error_names_what_was_tried(tmp_path):
    env = dict(os.environ, LIGHTHILL_LIBRARY=str(tmp_path / "nope.so"))
    p = subprocess.run([sys.executable, "-c", "import lighthill"], env=env, capture_output=True,
                       text=True)
    assert p.returncode != 0
    assert "ImportError" in p.stderr and "LIGHTHILL_LIBRARY" in p.stderr


def test_amphibot3(model, cli):
    assert (model.nmod, model.njnt, model.nbody, model.nmotor) == (7, 14, 15, 7)
    assert model.nq == 6 + 2 * 14 + 6 * 7
    assert model.name == "amphibot3"
    assert model.torque_limit == 0.57
    assert model.total_mass == pytest.approx(7 * 0.218 + 0.248)
    assert model.total_length == pytest.approx(0.879)
    assert model.hydro == {"reactive": True, "caudal": True, "resistive": True}
    assert model.to_json() == cli("model", "show")


def test_default_gait_bitwise(model):
    g = model.default_gait()
    assert g == lh.Gait()  # 1 Hz, 25 deg, 0.5, 0: lh_gait_default's bits
    assert g.amp == 25.0 * np.pi / 180.0


def test_json_round_trip_and_load(model, root):
    m2 = lh.Model.from_json(model.to_json())
    assert m2.to_json() == model.to_json()
    eel = lh.Model.load(os.path.join(root, "models", "eel12.json"))
    assert eel.nmod == 12 and eel.name != "amphibot3"
    assert lh.Model.load(os.path.join(root, "models", "amphibot3.json")).to_json() == \
        model.to_json()


def test_model_errors(tmp_path):
    with pytest.raises(lh.ModelError, match="nope.json"):
        lh.Model.load(tmp_path / "nope.json")
    bad = tmp_path / "bad.json"
    bad.write_text("this is not JSON {")
    with pytest.raises(lh.ModelError, match="bad.json"):
        lh.Model.load(bad)
    with pytest.raises(lh.ModelError):
        lh.Model.from_json("[1, 2")
    j = json.loads(lh.Model.amphibot3().to_json())
    j["fluid"]["density"] = -1
    with pytest.raises(lh.ModelError, match="density"):
        lh.Model.from_json(json.dumps(j))
    with pytest.raises(TypeError):
        lh.Model.from_json(42)
    with pytest.raises(TypeError):
        lh.Model.load(3.5)
    with pytest.raises(TypeError):
        lh.Model()


def test_with_hydro(model, cli):
    m = model.with_hydro(reactive=False)
    assert m.hydro == {"reactive": False, "caudal": True, "resistive": True}
    assert model.hydro["reactive"]  # the original is unchanged
    assert m.with_hydro(reactive=True).to_json() == model.to_json()
    r = lh.swim(m, duration=1.5)
    j = json.loads(cli("swim", "--no-reactive", "--duration", 1.5, "--json", "--quiet"))
    assert r.speed_mps == j["speed"] and r.x == j["x"]
    with pytest.raises(TypeError):
        model.with_hydro(caudal="no")


def test_gait_validation():
    g = lh.Gait(freq=0.8, amp_deg=30, waves=1, turn=0.1, ramp=0.5)
    assert g.amp == 30 * np.pi / 180 and g.amp_deg == 30 and g.period == 1 / 0.8
    assert g.replace(turn=0.2).turn == 0.2 and g.replace(turn=0.2).amp == g.amp
    for bad in (dict(freq=float("nan")), dict(freq=-1.0), dict(freq=0.0),
                dict(amp_deg=float("inf")), dict(ramp=-1.0), dict(waves=float("nan"))):
        with pytest.raises(lh.GaitError):
            lh.Gait(**bad)
        with pytest.raises(ValueError):
            lh.Gait(**bad)
    for bad in (dict(freq="1"), dict(amp_deg=[25]), dict(turn=None), dict(cpg="yes"),
                dict(freq=True)):
        with pytest.raises(TypeError):
            lh.Gait(**bad)


def test_library_lookup_order(tmp_path):
    """A copy of the package outside the source tree: _install.py names the library; without
    it (and nothing for find_library) the ImportError lists what was tried."""
    import ctypes.util
    import shutil
    pkg = tmp_path / "site" / "lighthill"
    shutil.copytree(os.path.dirname(lh.__file__), pkg,
                    ignore=shutil.ignore_patterns("__pycache__", "_install.py"))
    env = {k: v for k, v in os.environ.items() if k != "LIGHTHILL_LIBRARY"}
    env["PYTHONPATH"] = str(tmp_path / "site")
    code = "import lighthill; print(lighthill.LIBRARY)"
    if ctypes.util.find_library("lighthill") is None:
        p = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                           cwd=str(tmp_path))
        assert p.returncode != 0 and "tried" in p.stderr and "source tree" in p.stderr
    (pkg / "_install.py").write_text("LIBRARY = %r\n" % lh.LIBRARY)
    p = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                       cwd=str(tmp_path))
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == lh.LIBRARY


def test_gait_amp_in_one_unit():
    """amp (rad) and amp_deg (deg) are one field: giving both is an error, not a silent pick."""
    with pytest.raises(TypeError, match="amp"):
        lh.Gait(amp=0.4, amp_deg=30)
    with pytest.raises(TypeError, match="amp"):
        lh.Gait().replace(amp=0.4, amp_deg=30)
    assert lh.Gait(amp=0.4).amp == 0.4 and lh.Gait(amp_deg=30).amp_deg == 30
    assert lh.Gait().amp_deg == 25.0  # neither: 25 deg
    assert lh.Gait(amp_deg=30).replace(amp=0.1).amp == 0.1


def test_no_nul_and_no_wrapped_ints(tmp_path, model):
    """Strings with a NUL (which C would cut short) and ints beyond the C type (which ctypes
    would wrap) are refused, naming the argument."""
    p = tmp_path / "x.json"
    p.write_text(model.to_json())
    assert lh.Model.load(str(p)).name == model.name
    for bad in (str(p) + "\0junk", os.fsencode(str(p)) + b"\0junk"):
        with pytest.raises(ValueError, match="path: .* NUL"):
            lh.Model.load(bad)
    with pytest.raises(ValueError, match="filename: .* NUL"):
        lh.Model.from_json(model.to_json(), filename="a\0b")
    with pytest.raises(ValueError, match="NUL"):
        model.with_values({"fluid.cd\0x": 2.0})
    with pytest.raises(ValueError, match="nmod: 100000000000000000000 must be <= 10000000"):
        lh.Model.amphibot_like(10 ** 20)
    with pytest.raises(ValueError, match="nmod: 10000001 must be <= 10000000"):
        lh.Model.amphibot_like(10 ** 7 + 1)
    assert lh.Model.amphibot_like(33).nmod == 33  # no cap (the library sizes models to them)
    with pytest.raises(ValueError, match="cycle: .* out of range"):
        lh.lateral(model, cycle=2 ** 70)
    with pytest.raises(ValueError, match="threads"):
        lh.sweep(model, freq=1.0, amp_deg=25, waves=0.5, duration=1.0, threads=2 ** 32 + 1)
    if lh._lib.lh_optimize_available():
        for kw in (dict(seed=2 ** 70), dict(seed=-1), dict(evals=2 ** 64), dict(starts=2 ** 31)):
            with pytest.raises(ValueError, match=list(kw)[0]):
                lh.optimize(model, freq=(0.5, 1.0), duration=1.0, **dict(dict(evals=4), **kw))


def test_namespace_and_docstrings():
    """Only the names of __all__ (no lighthill.numpy), each public callable documented: the
    functions and classes of __all__ and their public methods and properties."""
    assert not hasattr(lh, "numpy")
    for name in dir(lh):
        if not name.startswith("_"):
            assert name in lh.__all__ or name in ("animate", "fitplot", "envs"), name  # submodules
    missing = []
    for name in lh.__all__:
        obj = getattr(lh, name)
        if not callable(obj):
            continue
        if not (obj.__doc__ or "").strip():
            missing.append(name)
        if isinstance(obj, type):
            for k, v in vars(obj).items():
                if k.startswith("_"):
                    continue
                f = v.__func__ if isinstance(v, (classmethod, staticmethod)) else v
                if (callable(f) or isinstance(f, property)) and not (f.__doc__ or "").strip():
                    missing.append("%s.%s" % (name, k))
    assert not missing, "no docstring: %s" % ", ".join(missing)


def test_with_values_moves_the_joints(root):
    """segment.length[1] set on eel12 (docs/api.md, Spec and compiled model): the joints behind it
    move, the offsets being derived, and the model swims as the file edited by hand, bitwise."""
    path = os.path.join(root, "models", "eel12.json")
    eel = lh.Model.load(path)
    assert eel.total_length == pytest.approx(1.364)
    m = eel.with_values({"segment.length[1]": 0.2})
    assert m.total_length == pytest.approx(1.467)
    assert m.value("joint.offset[2]") == 0.2 and m.value("joint.offset[4]") == 0.097
    text = open(path).read().replace("[0.097, 0.097,", "[0.097, 0.2,", 1)
    hand = lh.Model.from_json(text)
    assert m.total_length == hand.total_length and m.to_json() == hand.to_json()
    a, b = lh.swim(m, duration=3), lh.swim(hand, duration=3)
    assert a.speed == b.speed and a.x == b.x
    assert a.speed != lh.swim(eel, duration=3).speed
    # the model file written back leaves the offsets to their rule
    assert '"offset"' not in m.to_json()


def test_accessors(root, model):
    assert model.value("fluid.cd") == 1.75 and model.value("segment.length[7]") == 0.2
    with pytest.raises(lh.ModelError, match="differ"):
        model.value("segment.length")
    with pytest.raises(lh.ModelError, match="nope.x"):
        model.value("nope.x")
    eel = lh.Model.load(os.path.join(root, "models", "eel3d.json"))
    assert eel.name == "eel3d"
    assert eel.joint_axis(1) == (0.0, 0.0, 1.0) and eel.joint_axis(2) == (0.0, 1.0, 0.0)
    assert [eel.motor_law(i) for i in (1, 2)] == ["yaw", "pitch"]
    g = eel.default_gait()
    assert g.amp_deg == 20 and g.ramp == 1 and g.waves == 1


def test_any_length():
    """No module cap (docs/api.md, Ownership): a 200-module AmphiBot-like chain swims, in a run
    and stepped through a Simulation whose views are sized to it."""
    m = lh.Model.amphibot_like(200)
    assert (m.nmod, m.njnt, m.nbody) == (200, 400, 401)
    r = lh.swim(m, duration=1.2, dt=5e-4)
    assert r.status == "ok" and r.periods >= 1
    assert np.isfinite(r.speed) and 0.01 < r.speed < 2, r.speed
    sim = lh.Simulation(m)
    assert sim.r.shape == (400,) and sim.q.shape == (m.nq,) and sim.tau.shape == (400,)
    sim.step(5e-4, 20)
    assert np.all(np.isfinite(sim.q)) and sim.time == pytest.approx(0.01)
    x, y = sim.midline()
    assert x.shape == (202,)  # 201 segments and the tail tip
    c = m.copy()
    assert c.to_json() == m.to_json()
