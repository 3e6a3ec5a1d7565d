# SPDX-License-Identifier: MIT
"""The adaptive integrator and the exact drag integrals from Python, equal to the CLI's."""
import json

import pytest

import lighthill as lh


def test_dp54_equals_cli(model, cli):
    r = lh.swim(model, lh.Gait(), duration=3, integrator="dp54", rtol=1e-5)
    o = json.loads(cli("swim", "--json", "--duration", 3, "--integrator", "dp54", "--rtol", 1e-5))
    assert r.integrator == "dp54" and r.speed_mps == o["speed"] and r.rhs_evals == o["rhs_evals"]
    rk = lh.swim(model, lh.Gait(), duration=3)
    assert rk.rhs_evals == 1 + 4 * 6000 and r.rhs_evals < rk.rhs_evals
    assert abs(r.speed_mps - rk.speed_mps) < 1e-4 * rk.speed_mps


def test_integrator_errors(model):
    with pytest.raises(ValueError):
        lh.swim(model, integrator="euler")
    # run options, not gaits: OptionError (a ValueError, not a GaitError)
    with pytest.raises(lh.OptionError, match="rtol"):
        lh.swim(model, rtol=1e-3)  # rk4 has no tolerance
    with pytest.raises(lh.OptionError, match="rtol"):
        lh.swim(model, integrator="dp54", rtol=5.0)
    with pytest.raises(lh.OptionError, match="atol"):
        lh.swim(model, integrator="dp54", atol=float("nan"))
    with pytest.raises(lh.OptionError, match="integrator"):
        lh.swim(model, integrator="euler")


def test_quadrature(model, cli):
    ex = model.with_quadrature("exact")
    assert ex.quadrature == "exact" and model.quadrature == "gauss"
    r = lh.swim(ex, lh.Gait(), duration=3)
    o = json.loads(cli("swim", "--json", "--duration", 3, "--quadrature", "exact"))
    assert r.speed_mps == o["speed"]
    assert r.speed_mps != lh.swim(model, lh.Gait(), duration=3).speed_mps
    with pytest.raises(ValueError):
        model.with_quadrature("trapez")
