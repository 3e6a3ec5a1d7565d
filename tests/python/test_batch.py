# SPDX-License-Identifier: MIT
"""lighthill.Batch: n robots in lockstep, each bitwise the Simulation that runs it alone (every
control mode, gaits changed between calls, law and CPG on the lanes), whatever the threads and
the lanes; a diverging robot frozen with its message and the others unchanged; resets of a
subset and seeded noise; recordings; bad input."""
import math

import numpy as np
import pytest

import lighthill as lh

DT = 5e-4
N = 9


def _setup(model, i, c):
    """Robot i's gait, control and inputs at call c."""
    g = lh.Gait(freq=0.5 + 0.1 * i + 0.05 * c, amp_deg=15 + 2 * i, waves=0.5 + 0.1 * (i % 4),
                turn=0.05 * (i % 3) - 0.05, cpg=i % 3 == 1, ramp=0.3 if i == 4 else 0.0)
    mode = {6: "setpoint", 7: "torque", 8: "ideal"}.get(i, "gait")
    k = np.arange(model.nmotor)
    u = 0.05 * np.sin(0.7 * k + c) if mode == "torque" else 0.2 * np.cos(0.3 * k + c)
    return g, mode, u


def _run(model, threads=1, lanes=True, poison=None, calls=4):
    """The batch and N Simulations through `calls` calls of k steps; poison(b, sims) before
    call 2."""
    b = lh.Batch(model, N, threads=threads, lanes=lanes)
    sims = [lh.Simulation(model) for _ in range(N)]
    bad = set()
    for c in range(calls):
        for i in range(N):
            g, mode, u = _setup(model, i, c)
            if c == 0:
                b.reset([i], gait=g)
                sims[i].reset(g)
            b.set_gait(i, g)
            sims[i].gait = g
            modes = list(b.control)
            modes[i] = mode
            b.control = modes
            sims[i].control = mode
            b.ctrl[i] = u if mode == "setpoint" else 0.0
            b.tau[i] = u if mode == "torque" else 0.0
            sims[i].ctrl = u
        if poison and c == 2:
            poison(b, sims)
        k = 150 + 37 * c
        b.step(DT, k)
        for i, s in enumerate(sims):
            if i in bad:
                continue
            try:
                s.step(DT, k)
            except lh.DivergedError:
                bad.add(i)
    return b, sims, bad


def test_bitwise_every_mode(model):
    b, sims, bad = _run(model)
    assert not bad and np.all(b.status == 0)
    assert b.control[6:] == ("setpoint", "torque", "ideal")
    for i, s in enumerate(sims):
        assert np.array_equal(b.q[i], s.q), "robot %d (%s)" % (i, b.control[i])
        assert b.time[i] == s.time
    o, = [b.observe()]
    for i, s in enumerate(sims):
        so = s.observe()
        for k in so:
            assert np.array_equal(o[k][i], so[k]), (i, k)
    # the robots moved, each its own way
    assert np.all(np.abs(b.pose[:, :2]).sum(1) > 1e-3)
    assert len({float(x) for x in b.pose[:, 0]}) == N


def test_threads_and_lanes_same_bits(model):
    b1, _, _ = _run(model, threads=1)
    b3, _, _ = _run(model, threads=3)
    b0, _, _ = _run(model, threads=2, lanes=False)
    assert np.array_equal(b1.q, b3.q) and np.array_equal(b1.time, b3.time)
    assert np.array_equal(b1.q, b0.q) and np.array_equal(b1.time, b0.time)


def test_diverging_robot_frozen(model):
    def poison(b, sims):
        b.q[5, model.layout["rdot"] + 1] = np.nan  # a law robot (on the lanes)
        sims[5].q[model.layout["rdot"] + 1] = np.nan
        b.tau[7] = 1e9  # a torque robot
        sims[7].ctrl = 1e9

    clean, _, _ = _run(model)
    b, sims, bad = _run(model, threads=2, poison=poison)
    assert bad == {5, 7}
    assert list(np.nonzero(b.status)[0]) == [5, 7]
    assert not b.ok[5] and b.ok[4]
    for i in (5, 7):
        assert b.message(i) == sims[i].message and "at t = " in b.message(i)
        assert b.time[i] == sims[i].time
        assert np.array_equal(b.q[i, :6], sims[i].q[:6])
    assert b.messages[0] == ""
    for i in set(range(N)) - {5, 7}:
        assert np.array_equal(b.q[i], clean.q[i]), i
    t5 = b.time[5]
    b.step(DT, 10)  # frozen: no longer stepped
    assert b.time[5] == t5 and b.time[0] == clean.time[0] + 10 * DT
    b.reset([5])
    assert b.status[5] == 0 and b.message(5) == "" and b.time[5] == 0
    b.step(DT, 10)
    assert b.status[5] == 0 and np.isclose(b.time[5], 10 * DT)


def test_reset_mask_and_noise(model):
    b = lh.Batch(model, 6, gait=[lh.Gait(freq=0.5 + 0.1 * i) for i in range(6)], threads=1)
    b.step(DT, 50)
    q = b.q.copy()
    mask = np.array([True, False, True, False, False, False])
    b.reset(mask, noise=0.01, seed=7)
    assert np.array_equal(b.q[~mask], q[~mask])
    assert np.all(b.time[mask] == 0) and np.all(b.time[~mask] > 0)
    assert b.freq[2] == 0.7  # the gait is kept
    rest = lh.Simulation(model, lh.Gait(freq=0.5))
    assert np.array_equal(b.pose[0], rest.pose) and not np.array_equal(b.r[0], rest.r)
    assert np.all(np.abs(b.r[mask]) <= 0.01) and np.all(np.abs(b.rdot[mask]) <= 0.01)
    r1 = b.q[mask].copy()
    b.reset(mask, noise=0.01, seed=7)
    assert np.array_equal(b.q[mask], r1)  # the same seed, the same numbers
    b.reset(mask, noise=0.01, seed=8)
    assert not np.array_equal(b.q[mask], r1)
    b.reset([1, 3], gait=lh.Gait(freq=0.9))
    assert list(b.freq) == [0.5, 0.9, 0.7, 0.9, 0.9, 1.0]


def test_gait_arrays(model):
    b = lh.Batch(model, 4, threads=1)
    b.freq = [0.6, 0.7, 0.8, 0.9]
    b.amp = np.array([10, 20, 30, 40]) * math.pi / 180  # (as Gait converts amp_deg)
    b.waves = 0.75
    b.turn = [0, 0.1, -0.1, 0.2]
    b.reset()  # each from rest with its gait (the CPG block of the state starts from it)
    b.step(DT, 100)
    for i in range(4):
        s = lh.Simulation(model, lh.Gait(freq=[0.6, 0.7, 0.8, 0.9][i], amp_deg=10 * (i + 1),
                                         waves=0.75, turn=[0, 0.1, -0.1, 0.2][i]))
        s.step(DT, 100)
        assert np.array_equal(b.q[i], s.q)
    assert b.gait(1).freq == 0.7


def test_record_robot(model, tmp_path):
    b = lh.Batch(model, 3, threads=1)
    b.freq = [0.8, 1.0, 1.2]
    b.record(1, fps=50)
    for _ in range(30):
        b.step(DT, 7)  # frames at 0.02 s split the calls: the same bits
    rec = b.recording(1)
    ref = lh.Batch(model, 3, threads=1)
    ref.freq = [0.8, 1.0, 1.2]
    ref.step(DT, 210)
    assert np.array_equal(b.q, ref.q)
    assert rec["frames"] == len(rec["t"]) == 6  # t = 0, 0.02, ..., 0.1
    assert np.allclose(rec["t"], np.arange(6) * 0.02, atol=1e-12)
    assert rec["x"].shape == (6, len(lh.Simulation(model).midline()[0]))
    p = tmp_path / "rec.json"
    rec.save(p)
    back = lh.load_recording(p)
    assert np.array_equal(back["x"], rec["x"]) and back["frames"] == 6
    with pytest.raises(ValueError, match="not being recorded"):
        b.recording(0)


def test_bad_input(model):
    with pytest.raises(ValueError, match="n: 0 must be >= 1"):
        lh.Batch(model, 0)
    with pytest.raises(TypeError):
        lh.Batch(model, 2.5)
    with pytest.raises(ValueError, match="2 gaits for 3 robots"):
        lh.Batch(model, 3, gait=[lh.Gait(), lh.Gait()])
    b = lh.Batch(model, 3, threads=1)
    with pytest.raises(ValueError, match=r"shape"):
        b.q = np.zeros((2, b.nq))
    with pytest.raises(ValueError, match="NaN"):
        b.ctrl = np.full((3, model.nmotor), np.nan)
    with pytest.raises(TypeError):
        b.tau = "1"
    with pytest.raises(ValueError, match="NaN"):
        b.freq = [1.0, np.nan, 1.0]
    with pytest.raises(ValueError, match=r"shape \(3,\)"):
        b.freq = [1.0, 1.0]
    b.freq = [1.0, 1000.0, 1.0]  # a period of 2 steps: refused at the step, naming the robot
    with pytest.raises(lh.GaitError, match="robot 1: gait freq"):
        b.step(DT)
    assert np.all(b.time == 0)
    b.freq = 1.0
    with pytest.raises(lh.GaitError, match="dt"):
        b.step(float("nan"))
    with pytest.raises(ValueError):
        b.step(DT, -1)
    with pytest.raises(lh.OptionError):
        b.control = "fast"
    with pytest.raises(ValueError, match="control: 2 names"):
        b.control = ["gait", "gait"]
    with pytest.raises(ValueError, match="mask"):
        b.reset(np.ones(2, dtype=bool))
    with pytest.raises(ValueError, match="mask"):
        b.reset([5])
    with pytest.raises(ValueError, match="noise"):
        b.reset(noise=-1)
    with pytest.raises(ValueError, match="i: 3"):
        b.set_gait(3, lh.Gait())
    with pytest.raises(TypeError):
        b.set_gait(0, {"freq": 1})
    with pytest.raises(AttributeError):
        b.status = 0
    with pytest.raises(ValueError):
        b.status[0] = 1  # read-only view
    q = b.q
    b.close()
    for f in (lambda: b.step(), lambda: b.reset(), lambda: b.observe(), lambda: b.message(0),
              lambda: b.record(0)):
        with pytest.raises(ValueError, match="closed"):
            f()
    assert q.sum() == q.sum()  # the views outlive close (no freed memory behind them)
    assert "closed" in repr(b)


def test_3d_model_scalar_path(root):
    m = lh.Model.load(root + "/models/eel3d.json")
    b = lh.Batch(m, 3, threads=2)
    b.freq = [0.6, 0.8, 1.0]
    b.step(DT, 120)
    for i in range(3):
        s = lh.Simulation(m, b.gait(i))
        s.step(DT, 120)
        assert np.array_equal(b.q[i], s.q)
    o = b.observe()
    assert o["pose"].shape == (3, 7) and o["vel"].shape == (3, 3)
    assert np.all(np.isfinite(o["speed"])) and math.isfinite(float(o["kinetic"][0]))


def test_step_mask(model):
    """step(mask=...) steps only those robots; the others keep their bits and clocks."""
    b = lh.Batch(model, 5, gait=[lh.Gait(freq=0.6 + 0.1 * i) for i in range(5)], threads=2)
    ref = lh.Batch(model, 5, gait=[lh.Gait(freq=0.6 + 0.1 * i) for i in range(5)], threads=1)
    q0 = b.q.copy()
    b.step(DT, 40, mask=[0, 2, 3])
    ref.step(DT, 40)
    assert np.array_equal(b.q[[1, 4]], q0[[1, 4]]) and np.all(b.time[[1, 4]] == 0)
    assert np.array_equal(b.q[[0, 2, 3]], ref.q[[0, 2, 3]])
    b.step(DT, 40, mask=np.array([False, True, False, False, True]))
    assert np.array_equal(b.q, ref.q) and np.array_equal(b.time, ref.time)
    with pytest.raises(ValueError, match="mask"):
        b.step(DT, 1, mask=[7])
