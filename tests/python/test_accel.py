# SPDX-License-Identifier: MIT
import json

import numpy as np
import pytest

import lighthill as lh


def state(n, seed):
    rng = np.random.default_rng(seed)
    return dict(r=rng.uniform(-0.5, 0.5, n).tolist(), rdot=rng.uniform(-3, 3, n).tolist(),
                eta0=[rng.uniform(-0.5, 0.5), rng.uniform(-0.2, 0.2), 0, 0, 0,
                      rng.uniform(-1, 1)],
                tau=rng.uniform(-0.5, 0.5, n).tolist())


@pytest.mark.parametrize("seed", [1, 2])
def test_accel_equals_cli(model, cli, seed):
    s = state(model.njnt, seed)
    j = json.loads(cli("accel", input=json.dumps(s)))
    e, rdd = lh.accel(model, s["r"], s["rdot"], s["eta0"], s["tau"])
    assert e.shape == (6,) and rdd.shape == (model.njnt,)
    assert e.tolist() == j["eta0_dot"]
    assert rdd.tolist() == j["rddot"]


def test_accel_hydro_off_equals_cli(model, cli):
    s = state(model.njnt, 3)
    s["hydro"] = {"reactive": False, "resistive": False}
    j = json.loads(cli("accel", input=json.dumps(s)))
    e, rdd = lh.accel(model.with_hydro(reactive=False, resistive=False), s["r"], s["rdot"],
                      s["eta0"], s["tau"])
    assert e.tolist() == j["eta0_dot"] and rdd.tolist() == j["rddot"]


def test_accel_other_model(root, cli):
    path = root + "/models/tapered.json"
    m = lh.Model.load(path)
    s = state(m.njnt, 4)
    j = json.loads(cli("accel", "--model", path, input=json.dumps(s)))
    e, rdd = lh.accel(m, np.array(s["r"]), s["rdot"], tuple(s["eta0"]), s["tau"])
    assert e.tolist() == j["eta0_dot"] and rdd.tolist() == j["rddot"]


def test_accel_bad_input(model):
    n = model.njnt
    z, e6 = np.zeros(n), np.zeros(6)
    with pytest.raises(ValueError):
        lh.accel(model, np.zeros(n - 1), z, e6, z)  # wrong length
    with pytest.raises(ValueError):
        lh.accel(model, np.zeros((2, n)), z, e6, z)  # 2-D
    with pytest.raises(ValueError):
        lh.accel(model, z, z, np.zeros(5), z)
    with pytest.raises(ValueError):
        lh.accel(model, z, z, e6, np.full(n, np.nan))
    with pytest.raises(ValueError):
        lh.accel(model, z, z, [0, 0, 1, 0, 0, 0], z)  # V_z != 0: planar
    with pytest.raises(TypeError):
        lh.accel(model, "r", z, e6, z)
    with pytest.raises(TypeError):
        lh.accel(model, ["a"] * n, z, e6, z)
    with pytest.raises(TypeError):
        lh.accel(model, z + 1j, z, e6, z)
    with pytest.raises((TypeError, ValueError)):
        lh.accel(model, [[1, 2], [3]], z, e6, z)
    # an integer array is converted, not refused
    e, rdd = lh.accel(model, np.zeros(n, dtype=int), z, e6, z)
    assert np.all(np.isfinite(rdd))


def test_accel_hybrid_equals_cli_and_round_trips(model, cli):
    """Motors' accelerations imposed, springs' torques given (the ideal servo's split)."""
    s = state(model.njnt, 7)
    n = model.njnt
    rng = np.random.default_rng(7)
    rdd = [float(rng.uniform(-5, 5)) if j % 2 == 0 else None for j in range(n)]
    tau = [None if j % 2 == 0 else s["tau"][j] for j in range(n)]
    s2 = dict(s, tau=tau, rddot=rdd)
    j = json.loads(cli("accel", input=json.dumps(s2)))
    e, q, t = lh.accel(model, s["r"], s["rdot"], s["eta0"], tau=tau, rddot=rdd)
    assert e.tolist() == j["eta0_dot"] and q.tolist() == j["rddot"] and t.tolist() == j["tau"]
    e2, q2 = lh.accel(model, s["r"], s["rdot"], s["eta0"], t)
    S = 1 + np.abs(q).sum()
    assert np.all(np.abs(q2 - q) <= 1e-12 * S) and np.all(np.abs(e2 - e) <= 1e-12 * S)
    with pytest.raises(ValueError, match="exactly one"):
        lh.accel(model, s["r"], s["rdot"], s["eta0"], tau=s["tau"], rddot=rdd)


def test_accel_output_not_finite_raises(model, cli):
    """An output that is not finite raises DivergedError (lh_accel_output_check), as the CLI
    exits 1 ("not finite"), instead of returning NaN arrays."""
    n = model.njnt
    r, rdot, eta0 = np.zeros(n), np.zeros(n), np.zeros(6)
    tau = np.full(n, 1e308)
    with pytest.raises(lh.DivergedError, match="the output .* is not finite"):
        lh.accel(model, r, rdot, eta0, tau)
    with pytest.raises(lh.DivergedError, match="not finite"):
        lh.accel3d(model, r, rdot, eta0, tau)
    with pytest.raises(lh.DivergedError, match="not finite"):
        lh.accel(model, r, rdot, eta0, tau=list(tau[:-1]) + [None], rddot=[None] * (n - 1) + [0])


def test_accel3d_quaternion_scale(model):
    """Any finite non-zero quat0 is an orientation however small or large its entries (the
    library scales it): [1e308, 1e308, 0, 0] is (1, 1, 0, 0), [1e-300, 0, 0, 0] is level."""
    n = model.njnt
    z, e = np.zeros(n), np.zeros(6)
    tau = np.linspace(-0.1, 0.1, n)
    big = lh.accel3d(model, z, z, e, tau, [1e308, 1e308, 0, 0])
    ref = lh.accel3d(model, z, z, e, tau, [1, 1, 0, 0])
    assert np.allclose(big[0], ref[0], rtol=1e-12, atol=1e-12)
    tiny = lh.accel3d(model, z, z, e, tau, [1e-300, 0, 0, 0])
    level = lh.accel3d(model, z, z, e, tau)
    assert np.allclose(tiny[0], level[0], rtol=1e-12, atol=1e-12)
    with pytest.raises(ValueError, match="zero quaternion"):
        lh.accel3d(model, z, z, e, tau, [0.0, 0, 0, 0])
