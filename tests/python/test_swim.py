# SPDX-License-Identifier: MIT
import json
import math

import numpy as np
import pytest

import lighthill as lh

# the Python key (2.0) and the JSON's first key (1.x, kept: docs/file-formats.md)
FIELDS = (("t_end_s", "t_end"), ("speed_mps", "speed"), ("speed_head_mps", "speed_head"),
          ("x", "x"), ("y", "y"), ("yaw", "yaw"), ("max_motor_torque_nm", "max_motor_torque"),
          ("radius_m", "radius"))


def same(a, b):
    """Exact equality, JSON null standing for NaN."""
    if b is None:
        return math.isnan(a)
    return a == b


def check_equal(r, j):
    for k, jk in FIELDS:
        assert same(r[k], j[jk]), (k, r[k], j[jk])
    assert r.direction.shape == (2,)
    assert all(same(a, b) for a, b in zip(r.direction, j["direction"]))
    assert set(j["thrust"]) == set(lh.THRUST_COMPONENTS)
    for k in j["thrust"]:
        assert same(r["thrust_%s_n" % k], j["thrust"][k]), k
    assert r.exceeds_torque_limit == j["torque_limited"]
    assert r.periods == j["periods"]
    assert r.model == j["model"] and r.status == j["status"] == "ok"
    for k in j["power"]:
        assert same(r["power_%s_w" % k], j["power"][k]), k
    for k in ("cost_of_transport", "energy_per_m_j", "efficiency", "saturated_fraction"):
        assert same(r[k], j[k]), k


@pytest.mark.parametrize("opts", [
    dict(),
    dict(freq=0.6, amp_deg=35, waves=1.0, turn=0.2, duration=7.0),
    dict(freq=1.2, amp_deg=20, waves=0.75, cpg=True, ramp=0.5),
])
def test_swim_equals_cli_json(model, cli, opts):
    opts = dict(opts)
    duration = opts.pop("duration", 4.0)
    args = ["swim", "--json", "--quiet", "--duration", duration]
    names = dict(freq="--freq", amp_deg="--amp", waves="--waves", turn="--turn", ramp="--ramp")
    for k, v in opts.items():
        if k == "cpg":
            args.append("--cpg")
        else:
            args += [names[k], repr(v)]
    j = json.loads(cli(*args))
    g = lh.Gait(**opts) if opts else None
    r = lh.swim(model, g, duration=duration)
    check_equal(r, j)
    if opts.get("turn"):
        assert math.isfinite(r.radius_m) and r.radius_m > 0


@pytest.mark.parametrize("opts,want", [
    (dict(amp_deg=0, duration=3.0), ["no_motion", "no_power"]),
    (dict(amp_deg=30, turn=4, duration=4.0), ["spinning"]),
    (dict(duration=2.0), ["startup"]),
    (dict(duration=3.0), []),
])
def test_swim_warnings_as_cli(model, cli, opts, want):
    """The library's warnings (docs/file-formats.md, Warnings), as the CLI's; undefined figures
    NaN where the CLI has null."""
    opts = dict(opts)
    duration = opts.pop("duration")
    names = dict(amp_deg="--amp", turn="--turn")
    args = ["swim", "--json", "--quiet", "--duration", duration]
    for k, v in opts.items():
        args += [names[k], repr(v)]
    j = json.loads(cli(*args))
    r = lh.swim(model, lh.Gait(**opts) if opts else None, duration=duration)
    assert r.warnings == j["warnings"] == want
    assert r.exceeds_torque_limit == j["exceeds_torque_limit"] == j["torque_limited"]
    for k in ("cost_of_transport", "energy_per_m_j", "efficiency"):
        assert same(r[k], j[k]), k


def test_swim_stop_distance_and_dt(model, cli):
    j = json.loads(cli("swim", "--json", "--quiet", "--duration", 10, "--dt", 1e-3,
                       "--stop-distance", 1.0))
    r = lh.swim(model, duration=10, dt=1e-3, stop_distance=1.0)
    check_equal(r, j)
    assert r.t_end_s < 10


def test_swim_other_model(root, cli):
    path = root + "/models/eel12.json"
    j = json.loads(cli("swim", "--json", "--quiet", "--duration", 2, "--model", path))
    check_equal(lh.swim(lh.Model.load(path), duration=2), j)


def test_swim_refused_step(model):
    with pytest.raises(lh.GaitError, match="dt"):
        lh.swim(model, duration=1, dt=1e-2)  # beyond the stiffest joint's stable step
    with pytest.raises(lh.GaitError, match="freq"):
        lh.swim(model, lh.Gait(freq=30.0), duration=1, dt=5e-3)  # 6.7 steps a period
    for kw in (dict(dt=float("nan")), dict(dt=-1e-3), dict(duration=0.0),
               dict(duration=1.0, dt=2.0), dict(stop_distance=-1.0)):
        with pytest.raises(ValueError):
            lh.swim(model, **kw)


def test_swim_diverges(stiff_fluid_model):
    with pytest.raises(lh.DivergedError) as e:
        lh.swim(stiff_fluid_model, duration=5, dt=5e-3)
    assert "diverged" in e.value.message and str(e.value) == e.value.message
    assert e.value.time >= 0 and math.isfinite(e.value.time)


def test_swim_wrong_types(model):
    with pytest.raises(TypeError):
        lh.swim("amphibot3")
    with pytest.raises(TypeError):
        lh.swim(model, gait={"freq": 1})
    with pytest.raises(TypeError):
        lh.swim(model, duration="10")
    with pytest.raises(TypeError):
        lh.swim(model, dt=np.array([5e-4, 5e-4]))


@pytest.mark.parametrize("args,kw", [(["--servo", "ideal"], dict(servo="ideal")),
                                     (["--saturate"], dict(saturate=True)),
                                     (["--servo", "ideal", "--cpg", "--ramp", 0.5],
                                      dict(servo="ideal", gait=lh.Gait(cpg=True, ramp=0.5)))])
def test_swim_servo_options_equal_cli(model, cli, args, kw):
    j = json.loads(cli("swim", "--json", "--quiet", "--duration", 3, *args))
    check_equal(lh.swim(model, duration=3, **kw), j)


def test_swim_bad_servo_options(model):
    with pytest.raises(ValueError, match="servo"):
        lh.swim(model, duration=1, servo="pid")
    with pytest.raises(TypeError, match="saturate"):
        lh.swim(model, duration=1, saturate="yes")
    with pytest.raises(ValueError, match="no limit"):
        lh.swim(model, duration=1, servo="ideal", saturate=True)
    with pytest.raises(lh.ModelError, match="torque_limit"):
        lh.Model.from_json(lh.Model.amphibot3().to_json().replace(
            '"torque_limit": 0.57', '"torque_limit": 0')).with_saturation(True)


def test_swim_short_run_as_cli(model, cli):
    """A run without a full period is "short", as the CLI says: the period's values NaN (its
    null), torque_limited None; x, y, yaw, t_end as the run left them."""
    j = json.loads(cli("swim", "--json", "--quiet", "--duration", 0.5))
    r = lh.swim(model, duration=0.5)
    assert j["status"] == "short" and r.status == "short" and r.periods == j["periods"] == 0
    assert math.isnan(r.speed_mps) and j["speed"] is None
    for k, jk in FIELDS:
        assert same(r[k], j[jk]), (k, r[k], j[jk])
    assert all(same(a, b) for a, b in zip(r.direction, j["direction"]))
    for k in j["thrust"]:
        assert same(r["thrust_%s_n" % k], j["thrust"][k]), k
    for k in j["power"]:
        assert same(r["power_%s_w" % k], j["power"][k]), k
    for k in ("cost_of_transport", "energy_per_m_j", "efficiency", "saturated_fraction"):
        assert same(r[k], j[k]), k
    assert r.exceeds_torque_limit is None and j["torque_limited"] is None
    assert lh.swim(model, duration=2.5).status == "ok"


def test_swim_limits_as_cli(model):
    """The CLI's limits (lh_run_limits_check): duration, steps, stop distance; OptionError for an
    option, GaitError for the step."""
    with pytest.raises(lh.OptionError, match="duration: 2e\\+06 s is too long"):
        lh.swim(model, duration=2e6)
    with pytest.raises(lh.GaitError, match="duration/dt"):
        lh.swim(model, duration=1e5, dt=1e-5)
    with pytest.raises(lh.OptionError, match="stop_distance"):
        lh.swim(model, stop_distance=2e6)
    with pytest.raises(lh.OptionError, match="duration"):
        lh.swim(model, duration=float("nan"))
    with pytest.raises(lh.OptionError, match="duration"):
        lh.swim(model, duration=-1)
    with pytest.raises(lh.OptionError, match=r"duration: 2e\+06 s is too long"):
        lh.record(model, duration=2e6)


def test_swim_planar_model_refuses_3d_laws(model, cli):
    """A pitch or roll law on a model without such motors is refused (lh_gait_model_check), as
    the CLI refuses --pitch-amp: not ignored."""
    g = lh.Gait(pitch_amp_deg=5)
    sim = lh.Simulation(model)

    def set_gait():
        sim.gait = g

    for run in (lambda: lh.swim(model, g, duration=1.0), lambda: lh.Simulation(model, g),
                set_gait, lambda: lh.lateral(model, g), lambda: lh.record(model, g, duration=1.0),
                lambda: lh.swim(model, g, duration=1.0, integrator="dp54")):
        with pytest.raises(lh.GaitError, match="pitch_amp: 5 deg, but the model amphibot3 has "
                                               "no pitch motor"):
            run()
    with pytest.raises(lh.GaitError, match="roll_waves"):
        lh.swim(model, lh.Gait(roll_waves=1.0), duration=1.0)
