# SPDX-License-Identifier: MIT
import gc

import numpy as np
import pytest

import lighthill as lh


def test_views_are_zero_copy(model):
    sim = lh.Simulation(model)
    assert sim.q.shape == (model.nq,) and sim.r.shape == (model.njnt,)
    assert sim.pose.shape == (3,) and sim.twist.shape == (3,)
    assert sim.ctrl.shape == (model.nmotor,) and sim.tau.shape == (model.njnt,)
    sim.q[0] = 1.25
    assert sim.pose[0] == 1.25
    lay = model.layout
    sim.r[2] = 0.3  # joint 3
    assert sim.q[lay["r"] + 2] == 0.3
    sim.rdot[0] = -0.5
    assert sim.q[lay["rdot"]] == -0.5
    q = sim.q
    sim.step(5e-4, 10)
    assert q is sim.q and sim.pose[0] == q[0] and q[0] != 1.25  # the view follows the step
    with pytest.raises(AttributeError):
        sim.model = lh.Model.amphibot_like(3)  # the views are sized for this model
    sim.reset()
    assert q[0] == 0.0 and sim.time == 0.0  # the same view, reset in place
    assert not sim.tau.flags.writeable
    with pytest.raises(ValueError):
        sim.tau[0] = 1.0


def test_views_outlive_the_simulation(model):
    sim = lh.Simulation(model)
    sim.step(5e-4, 100)
    q, x = sim.q, sim.pose[0]
    del sim
    gc.collect()
    assert q[0] == x  # the view keeps the buffer alive


def test_step_follows_run(model):
    """Stepping from Python gives lh_run's trajectory (to rounding: lh_run resets the clock to
    i dt, stepping adds dt)."""
    sim = lh.Simulation(model)
    sim.step(5e-4, 2000)
    r = lh.swim(model, duration=1.0)
    assert sim.time == pytest.approx(1.0, abs=1e-12)
    assert sim.pose[0] == pytest.approx(r.x, rel=1e-9, abs=1e-12)
    assert sim.pose[1] == pytest.approx(r.y, rel=1e-9, abs=1e-12)
    assert sim.pose[2] == pytest.approx(r.yaw, rel=1e-9, abs=1e-12)


def test_observe_and_midline(model):
    sim = lh.Simulation(model)
    sim.step(5e-4, 1000)
    o = sim.observe()
    assert o.energy == o.kinetic + o.spring and o.kinetic > 0
    assert o.impulse.shape == (3,) and o.thrust.shape == (4, 2)
    assert o.max_motor_torque == pytest.approx(np.max(np.abs(sim.tau[0::2])))
    x, y = sim.midline()
    assert x.shape == y.shape == (model.nmod + 2,)
    assert (x[0], y[0]) == (sim.pose[0], sim.pose[1])  # the nose is the head frame's origin
    seg = np.hypot(np.diff(x), np.diff(y))
    x0, y0, arc = lh.Simulation(model).midline(arc=True)
    assert arc[-1] == pytest.approx(model.total_length)
    assert seg == pytest.approx(np.diff(arc))  # rigid segments keep their lengths


def test_setpoint_control(model):
    sim = lh.Simulation(model)
    sim.control = "setpoint"
    assert sim.control == "setpoint"
    target = np.linspace(-0.3, 0.3, model.nmotor)
    sim.ctrl[:] = target
    sim.step(5e-4, 4000)  # 2 s: the PD settles
    motor_r = sim.r[0::2]  # SEA modules: motor joint, then spring joint
    assert np.max(np.abs(motor_r - target)) < 0.02
    assert np.all(sim.rd == target)
    sim.ctrl = 0.1  # a scalar fills every motor
    assert np.all(sim.ctrl == 0.1)


def test_torque_control(model):
    sim = lh.Simulation(model)
    sim.control = "torque"
    tq = np.linspace(0.05, 0.2, model.nmotor)
    sim.ctrl[:] = tq
    sim.step(5e-4, 50)
    sim.observe()  # refresh tau for the current state
    assert np.all(sim.tau[0::2] == tq)  # motor joints get exactly the commanded torque
    assert np.all(sim.tau[1::2] != 0)  # springs stay passive
    moved = sim.r.copy()
    sim2 = lh.Simulation(model)
    sim2.step(5e-4, 50)
    assert not np.allclose(moved, sim2.r)  # the control changed the motion


def test_gait_change_and_reset(model):
    sim = lh.Simulation(model, lh.Gait(freq=0.8))
    assert sim.gait.freq == 0.8 and sim.control == "gait"
    sim.step(5e-4, 10)
    sim.gait = sim.gait.replace(turn=0.3)
    assert sim.gait.turn == 0.3 and sim.gait.freq == 0.8
    sim.control = "torque"
    sim.reset(lh.Gait())
    assert sim.control == "gait" and sim.time == 0.0 and np.all(sim.ctrl == 0)
    assert sim.gait == lh.Gait()


def test_step_errors(model, stiff_fluid_model):
    sim = lh.Simulation(model)
    with pytest.raises(lh.GaitError, match="dt"):
        sim.step(1e-2)
    with pytest.raises(lh.GaitError):
        sim.step(float("nan"))
    with pytest.raises(TypeError):
        sim.step("5e-4")
    with pytest.raises(TypeError):
        sim.step(5e-4, 2.5)
    with pytest.raises(ValueError):
        sim.step(5e-4, -1)
    for n in (2**64, 10**9 + 1):  # at most a run's steps a call (it would run for days)
        with pytest.raises(ValueError, match="n: %d must be <= 1000000000" % n):
            sim.step(5e-4, n)
    assert sim.time == 0
    with pytest.raises(ValueError):
        sim.control = "position"
    with pytest.raises(TypeError):
        sim.control = 1
    with pytest.raises(TypeError):
        sim.gait = {"freq": 1}
    with pytest.raises(ValueError):
        sim.ctrl = np.zeros(model.nmotor + 1)
    with pytest.raises(TypeError):
        lh.Simulation(model, gait=1.0)
    d = lh.Simulation(stiff_fluid_model)
    with pytest.raises(lh.DivergedError) as e:
        d.step(5e-3, 1000)
    assert "diverged" in str(e.value) and e.value.time == d.time
    assert np.all(np.isfinite(d.q))  # the last good state


def test_settable_state(model):
    """The state views and the inputs are settable alike (sim.pose = [...] as sim.ctrl = ...),
    checked for length and finiteness; the outputs tau and rd say they are read-only."""
    sim = lh.Simulation(model)
    sim.pose = [0.5, -0.25, 0.1]
    assert list(sim.pose) == [0.5, -0.25, 0.1] and sim.q[0] == 0.5
    sim.r = np.full(model.njnt, 0.01)
    sim.rdot = 0.0  # a number fills the view
    sim.twist = [0.1, 0.0, 0.0]
    sim.q = sim.q.copy()
    sim.cpg = sim.cpg.copy()
    sim.ctrl = 0.2
    assert np.all(sim.r == 0.01) and sim.twist[0] == 0.1 and np.all(sim.ctrl == 0.2)
    pose = sim.pose
    sim.step(5e-4, 2)
    assert pose is sim.pose and pose[0] != 0.5  # still the view of the state
    with pytest.raises(ValueError, match="pose: expected 3 numbers"):
        sim.pose = [1.0, 2.0]
    with pytest.raises(ValueError, match="r: has a NaN"):
        sim.r = np.full(model.njnt, np.nan)
    for name in ("tau", "rd"):
        with pytest.raises(AttributeError, match="%s: an output .*read-only" % name):
            setattr(sim, name, 0.0)


def test_observe_every_lhobs_field(model):
    """observe() gives every field of lhObs, p_motor_positive and saturated included."""
    obs = lh._lib.lhObs._fields_
    sim = lh.Simulation(model.with_saturation(True))
    sim.step(5e-4, 400)
    o = sim.observe()
    for name, _ in obs:
        assert name in o, name
    assert o.p_motor_positive >= max(o.p_motor, 0.0) and isinstance(o.saturated, int)
    assert 0 <= o.saturated <= model.nmotor


def test_ideal_control_in_3d(root, model):
    """control = "ideal" drives a 3-D model as a planar one: the motors on the gait's set points
    (started there); swim(servo="ideal") runs it."""
    m3 = lh.Model.load(root + "/models/eel3d.json")
    sim = lh.Simulation(m3)
    sim.control = "ideal"
    assert sim.control == "ideal"
    r = lh.swim(m3, servo="ideal", duration=2.0)
    assert r.status == "ok" and r.max_motor_torque_nm > 0
    assert lh.swim(m3, integrator="dp54", duration=1.0).status == "ok"
    p = lh.Simulation(model)
    p.control = "ideal"
    assert p.control == "ideal"


def test_two_threads_lose_no_step(model):
    """Two threads stepping one simulation take turns (its lock): every step is taken."""
    import threading
    sim = lh.Simulation(model)
    n, dt = 400, 5e-4

    def work():
        for _ in range(n):
            sim.step(dt)

    ts = [threading.Thread(target=work) for _ in range(2)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    assert sim.time == pytest.approx(2 * n * dt, abs=1e-12)
    one = lh.Simulation(model)
    one.step(dt, 2 * n)
    assert np.array_equal(one.q, sim.q)  # the same steps, one after the other
