# SPDX-License-Identifier: MIT
"""A 3-D model from Python (docs/3d.md): the 7-entry pose and 6-entry twist views, the unit
quaternion after steps, the planar model's views unchanged."""
import json

import numpy as np

import lighthill as lh


def test_3d_views(root):
    m = lh.Model.load(root + "/models/eel3d.json")
    sim = lh.Simulation(m)
    assert sim.pose.shape == (7,) and sim.twist.shape == (6,)
    assert list(sim.pose) == [0, 0, 0, 1, 0, 0, 0]
    sim.step(5e-4, 2000)
    q = sim.pose[3:]
    assert abs(np.dot(q, q) - 1) < 1e-12
    assert sim.pose[0] < -0.01  # swims head first (1 s, with its 1 s smooth start)
    p = lh.Simulation(lh.Model.amphibot3())
    assert p.pose.shape == (3,) and p.twist.shape == (3,)


def test_3d_gait_and_pose(root):
    m = lh.Model.load(root + "/models/eel3d.json")
    assert m.is_3d and not lh.Model.amphibot3().is_3d
    g = m.default_gait().replace(pitch_offset_deg=2.0)
    assert g.pitch_offset_deg == 2.0 and g.waves == 1.0
    assert g.replace(turn=0.1).pitch_offset_deg == 2.0  # replace keeps the 3-D fields
    assert g != m.default_gait()
    sim = lh.Simulation(m, g)
    sim.step(2e-3, 2500)  # 5 s
    p = sim.head_pose()
    assert p.pos[2] < -0.1 and p.pitch < -0.05, p  # dives, nose down
    assert abs(np.dot(p.quat, p.quat) - 1) < 1e-12
    with np.testing.assert_raises(lh.GaitError):
        lh.Gait(pitch_amp_deg=100, pitch_offset_deg=90)


def test_impulse6_planar(model):
    """A planar model's 6-D impulse: observe()'s (P_x, P_y, L_z), nothing out of the plane."""
    sim = lh.Simulation(model)
    sim.step(5e-4, 1000)
    o = sim.observe()
    P = sim.impulse6()
    assert P.shape == (6,) and abs(P[0]) > 0.1
    assert np.allclose(P[[0, 1, 5]], o.impulse, rtol=1e-12, atol=1e-15), (P, o.impulse)
    assert list(P[2:5]) == [0, 0, 0]


def test_impulse6_3d(root):
    """eel3d with a pitch wave: observe()'s impulse holds (P_x, P_y, L_z) of the 6-D impulse;
    with the reactive forces alone (no drag, no caudal force) and neutral buoyancy no external
    force acts, so the linear impulse of bodies and fluid stays 0 from rest while the body
    moves; with drag it does not."""
    m = lh.Model.load(root + "/models/eel3d.json")
    g = m.default_gait().replace(pitch_amp_deg=10, pitch_waves=1.0)
    for hydro, conserved in ((dict(resistive=False, caudal=False), True), ({}, False)):
        sim = lh.Simulation(m.with_hydro(**hydro) if hydro else m, g)
        sim.step(5e-4, 2000)
        o = sim.observe()
        P = sim.impulse6()
        assert np.allclose(P[[0, 1, 5]], o.impulse, rtol=1e-12, atol=1e-15), (P, o.impulse)
        assert abs(sim.midline3d()[2]).max() > 1e-3  # the pitch wave moves it vertically
        if conserved:
            assert np.abs(P[:3]).max() < 1e-8, P
        else:
            assert abs(P[0]) > 0.1 and abs(P[2]) > 1e-3, P


def test_accel3d_planar(model):
    """The planar model through the 3-D path, level: the planar kernel's accelerations."""
    rng = np.random.default_rng(5)
    n = model.njnt
    r, rdot, tau = rng.uniform(-0.5, 0.5, n), rng.uniform(-3, 3, n), rng.uniform(-0.5, 0.5, n)
    eta0 = [0.3, -0.1, 0, 0, 0, 0.7]
    e, rdd = lh.accel(model, r, rdot, eta0, tau)
    e3, rdd3 = lh.accel3d(model, r, rdot, eta0, tau, quat0=[1, 0, 0, 0])
    assert np.allclose(e3, e, rtol=1e-10, atol=1e-10) and np.allclose(rdd3, rdd, rtol=1e-10,
                                                                      atol=1e-10)
    assert abs(e[0]) > 0.01


def test_accel3d_equals_cli(root, cli):
    import json
    path = root + "/models/eel3d.json"
    m = lh.Model.load(path)
    rng = np.random.default_rng(6)
    n = m.njnt
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    s = dict(r=rng.uniform(-0.3, 0.3, n).tolist(), rdot=rng.uniform(-2, 2, n).tolist(),
             tau=rng.uniform(-0.3, 0.3, n).tolist(), eta0=rng.uniform(-0.3, 0.3, 6).tolist(),
             quat0=q.tolist())
    j = json.loads(cli("accel", "--model", path, input=json.dumps(s)))
    e, rdd = lh.accel3d(m, s["r"], s["rdot"], s["eta0"], s["tau"], s["quat0"])
    assert e.tolist() == j["eta0_dot"] and rdd.tolist() == j["rddot"]


def test_accel3d_rddot(root, cli):
    """Imposed motions in 3-D (accel3d(rddot=), lh_accel3d_hybrid): forward dynamics with the
    returned torques gives back the imposed accelerations and the head's, to 1e-12 of their
    scale, at a random rolled and pitched state; the CLI's accel gives the same bits; planar
    models level through accel3d = accel(rddot=) to 1e-12."""
    import pytest
    path = root + "/models/eel3d.json"
    m = lh.Model.load(path)
    rng = np.random.default_rng(11)
    n = m.njnt
    for trial in range(5):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        r, rdot = rng.uniform(-0.4, 0.4, n), rng.uniform(-2, 2, n)
        eta0 = rng.uniform(-0.3, 0.3, 6)
        imp = rng.uniform(size=n) < 0.5
        tau = [None if i else float(x) for i, x in zip(imp, rng.uniform(-0.3, 0.3, n))]
        rdd = [float(x) if i else None for i, x in zip(imp, rng.uniform(-10, 10, n))]
        e, rdd_out, tau_out = lh.accel3d(m, r, rdot, eta0, tau, q, rddot=rdd)
        assert all(rdd_out[k] == rdd[k] for k in range(n) if imp[k])
        assert all(tau_out[k] == tau[k] for k in range(n) if not imp[k])
        e2, rdd2 = lh.accel3d(m, r, rdot, eta0, tau_out, q)
        scale = np.abs(rdd_out).sum() + np.abs(e).sum()
        assert np.abs(rdd2 - rdd_out).max() <= 1e-12 * scale
        assert np.abs(e2 - e).max() <= 1e-12 * scale
    s = dict(r=r.tolist(), rdot=rdot.tolist(), eta0=eta0.tolist(), quat0=q.tolist(), tau=tau,
             rddot=rdd)
    j = json.loads(cli("accel", "--model", path, input=json.dumps(s)))
    assert e.tolist() == j["eta0_dot"] and rdd_out.tolist() == j["rddot"]
    assert tau_out.tolist() == j["tau"]
    with pytest.raises(ValueError, match="joint 1"):
        lh.accel3d(m, r, rdot, eta0, [0.0] * n, q, rddot=[1.0] + [None] * (n - 1))
    a = lh.Model.amphibot3()
    n = a.njnt
    eta = [0.2, 0.05, 0, 0, 0, 0.3]
    rdd = [2.0 if a.njnt and k % 2 == 0 else None for k in range(n)]
    tau = [None if k % 2 == 0 else 0.01 for k in range(n)]
    p = lh.accel(a, [0.1] * n, [0.2] * n, eta, tau, rddot=rdd)
    t = lh.accel3d(a, [0.1] * n, [0.2] * n, eta, tau, rddot=rdd)
    for x, y in zip(p, t):
        assert np.allclose(x, y, rtol=1e-12, atol=1e-12 * np.abs(x).max())


def test_accel3d_gravity(root):
    """At rest and straight, gravity and buoyancy alone: eel3d's centres of buoyancy 5 mm above
    its centres of mass give a restoring roll moment rho V g h sin(phi), so the roll
    acceleration goes as -sin(phi) (quat0 sets gravity's direction; its norm does not matter);
    a body heavier than the water it displaces sinks, and upside down it accelerates the other
    way in its own frame."""
    m = lh.Model.load(root + "/models/eel3d.json")
    z = np.zeros(m.njnt)
    rolled = lambda deg: [np.cos(np.radians(deg) / 2), np.sin(np.radians(deg) / 2), 0, 0]
    w = {d: lh.accel3d(m, z, z, np.zeros(6), z, rolled(d))[0] for d in (10, 20, -10)}
    level = lh.accel3d(m, z, z, np.zeros(6), z)[0]
    assert w[10][3] < -1 and abs(level[3]) < 1e-12, (w[10], level)
    assert abs(w[20][3] / w[10][3] - np.sin(np.radians(20)) / np.sin(np.radians(10))) < 1e-9
    assert abs(w[-10][3] + w[10][3]) < 1e-12 * abs(w[10][3])
    e2 = lh.accel3d(m, z, z, np.zeros(6), z, 2 * np.array(rolled(10)))[0]
    assert np.allclose(e2, w[10], rtol=1e-12, atol=1e-12)
    heavy = m.with_values({"segment.volume": 0.8 * 0.218 / 1000})
    down = lh.accel3d(heavy, z, z, np.zeros(6), z)[0]
    up = lh.accel3d(heavy, z, z, np.zeros(6), z, [0, 1, 0, 0])[0]  # rolled 180 deg
    assert down[2] < -0.5 and abs(up[2] + down[2]) < 1e-9 * abs(down[2]), (down, up)
    with np.testing.assert_raises(ValueError):
        lh.accel3d(m, z, z, np.zeros(6), z, [0, 0, 0, 0])


def test_3d_lateral_thrust_sweep(root):
    """The 3-D measurements from Python: the CLI's columns (docs/3d.md)."""
    m = lh.Model.load(root + "/models/eel3d.json")
    g = m.default_gait().replace(pitch_offset_deg=1.0)
    lat = lh.lateral(m, g)
    assert lat.dir3[2] < -0.05 and abs(np.dot(lat.dir3, lat.dir3) - 1) < 1e-12
    assert lat.vert_max_m.shape == lat.lat_max_m.shape and lat.vert_max_m.max() > 1e-3
    th = lh.thrust_cycle(m, g)
    assert th.thrust_z.shape == th.thrust.shape and th.dir.shape == (3,)
    assert np.allclose(th.mean_z, (th.thrust_z * 5e-4).sum(axis=0))
    assert "thrust_z" not in lh.thrust_cycle(lh.Model.amphibot3())
    import json
    j = json.loads(m.to_json())
    j["gait"]["pitch_offset_deg"] = 1.0  # the sweep runs the model's gait at each grid point
    dive = lh.Model.from_json(json.dumps(j))
    sw = lh.sweep(dive, freq=[1], amp_deg=[20], waves=[1], duration=3, stop_distance=0)
    assert tuple(sw) == lh.SWEEP_COLUMNS_3D and sw.vz_mps[0] < -0.02 and sw.pitch_mean_rad[0] < 0
    flat = lh.sweep(m, freq=[1], amp_deg=[20], waves=[1], duration=3, stop_distance=0)
    assert abs(flat.vz_mps[0]) < 1e-9 and abs(flat.pitch_mean_rad[0]) < 1e-9
    sw2 = lh.sweep(lh.Model.amphibot3(), freq=[1], amp_deg=[20], waves=[1], duration=2)
    assert tuple(sw2) == lh.SWEEP_COLUMNS


def test_3d_dp54_and_ideal(root):
    """A 3-D model runs with dp54 (the Lie-group DP54, docs/3d.md) and the ideal servo, from
    swim, sweep and record; dp54 follows RK4 to its tolerance."""
    m = lh.Model.load(root + "/models/eel3d.json")
    g = m.default_gait().replace(pitch_offset_deg=1.0)
    rk = lh.swim(m, gait=g, duration=3.0)
    dp = lh.swim(m, gait=g, duration=3.0, integrator="dp54", rtol=1e-6, atol=1e-8)
    assert dp.status == "ok" and dp.rhs_evals < rk.rhs_evals
    assert abs(dp.speed_mps - rk.speed_mps) < 1e-7 * rk.speed_mps
    sw = lh.sweep(m, freq=1.0, amp_deg=20, waves=1.0, duration=2.0, integrator="dp54")
    assert sw.status[0] == "ok"
    assert len(lh.record(m, integrator="dp54", duration=1.0).t) > 1
    sw = lh.sweep(m, freq=1.0, amp_deg=20, waves=1.0, duration=2.0, servo="ideal")
    assert sw.status[0] == "ok"  # the ideal servo drives a 3-D model


def test_3d_drift_as_cli(root, cli, tmp_path):
    """A robot much heavier than the water sinks: swim() says so as the CLI does (status and
    warnings "drift"), and keeps the period's values (a drift is no short run)."""
    text = open(root + "/models/eel3d.json").read()
    heavy = text.replace('"width": 0.040,', '"width": 0.040, "volume": 1.09e-4,')
    assert heavy != text
    path = tmp_path / "heavy.json"
    path.write_text(heavy)
    r = lh.swim(lh.Model.load(str(path)), duration=4)
    j = json.loads(cli("swim", "--model", path, "--duration", 4, "--json"))
    assert r.status == j["status"] == "drift" and r.warnings == j["warnings"] == ["drift"]
    assert r.speed_mps == j["speed"] and np.isfinite(r.speed_mps)
    assert r.exceeds_torque_limit is j["exceeds_torque_limit"]


def test_cpg_every_motor(root, cli):
    """The CPG for every motor (docs/3d.md): Gait's cpg_pitch_* fields set cpg_axes; swim() gives
    the CLI's --cpg-pitch-offset run; replace() keeps them; a planar gait is as before; changing
    only the pitch chain's offset of a running Simulation turns level swimming into a dive."""
    import pytest
    path = root + "/models/eel3d.json"
    m = lh.Model.load(path)
    g0 = m.default_gait().replace(cpg=True)
    assert not g0.cpg_axes and g0.cpg_pitch_offset_deg == 0
    g = g0.replace(cpg_pitch_offset_deg=1.0)
    assert g.cpg_axes and g.cpg_pitch_offset_deg == 1.0 and g != g0
    assert g.replace(turn=0.0).cpg_axes  # replace keeps the per-axis CPG
    r = lh.swim(m, gait=g, duration=4.0)
    j = json.loads(cli("swim", "--model", path, "--cpg", "--cpg-pitch-offset", 1, "--duration", 4,
                       "--json"))
    assert r.speed_mps == j["speed"] and r.x == j["x"]
    with pytest.raises(lh.GaitError, match="cpg_pitch_offset"):
        lh.Gait(cpg=True, cpg_pitch_amp_deg=100, cpg_pitch_offset_deg=90)
    with pytest.raises(lh.GaitError, match="no pitch motor"):
        lh.swim(lh.Model.amphibot3(), gait=lh.Gait(cpg=True, cpg_pitch_offset_deg=1.0),
                duration=1.0)
    sim = lh.Simulation(m, g0.replace(cpg_pitch_offset_deg=0.0))
    sim.step(5e-4, 6000)
    z0 = sim.head_pose().pos[2]
    sim.gait = sim.gait.replace(cpg_pitch_offset_deg=1.0)  # the one command
    sim.step(5e-4, 12000)
    z1 = sim.head_pose().pos[2]
    assert abs(z0) < 1e-9 and z1 < -0.1, (z0, z1)
