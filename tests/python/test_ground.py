# SPDX-License-Identifier: MIT
"""Ground contact from Python (docs/conventions.md, Ground contact): Model.with_ground, the model
keys, the file, refusals naming the key, and a crawl the CLI's --ground and --mu give bitwise."""
import json

import pytest

import lighthill as lh


def test_with_ground_keys_and_file():
    m = lh.Model.amphibot3()
    assert not m.has_ground and not m.is_3d
    g = m.with_ground(-0.0285, slope_deg=5, mu=(0.2, 0.4, 0.6))
    assert g.has_ground and g.is_3d and not m.has_ground
    assert g.value("environment.ground_z") == -0.0285
    assert abs(g.value("environment.ground_slope_deg") - 5) < 1e-12
    assert g.value("environment.ground_mu_transverse") == 0.6
    assert g.value("environment.ground_stiffness") == 1e5  # the default
    e = json.loads(g.to_json())["environment"]
    assert e["ground_z"] == -0.0285 and e["ground_mu_backward"] == 0.4
    assert lh.Model.from_json(g.to_json()).to_json() == g.to_json()
    assert m.with_ground(0).has_ground  # z = 0 is a ground too
    with pytest.raises(lh.ModelError, match="ground_mu_forward"):
        m.with_ground(0, mu=(-1, 0.3, 0.3))
    with pytest.raises(lh.ModelError, match="ground_slope_deg"):
        m.with_ground(0, slope_deg=85)
    with pytest.raises(lh.ModelError, match="ground_stiffness"):
        m.with_ground(0, stiffness=0)


def test_crawl_as_cli(cli):
    m = lh.Model.amphibot3().with_ground(-0.0285, mu=(0.2, 0.2, 1.0))
    r = lh.swim(m, duration=2)
    j = json.loads(cli("swim", "--ground", -0.0285, "--mu", "0.2,0.2,1.0", "--duration", 2,
                       "--json"))
    assert r.x == j["x"] and r.y == j["y"] and r.z == j["z"]


def test_environment_outputs_as_cli(cli):
    # at rest on the ground out of the water: swim's immersed_fraction, ground_normal_n and
    # ground_friction_n are the CLI's (lhObs, lhPeriodStat) and the normal force the weight
    m = lh.Model.amphibot3().with_surface(-1).with_ground(-0.0285)
    j = json.loads(cli("swim", "--surface", -1, "--ground", -0.0285, "--amp", 0, "--duration", 3,
                       "--json"))
    r = lh.swim(m, gait=lh.Gait(amp_deg=0), duration=3)
    W = (7 * 0.218 + 0.248) * 9.81  # AmphiBot III's weight, N
    assert abs(r["ground_normal_n"] - W) < 1e-3 * W and r["immersed_fraction"] == 0
    for k in ("immersed_fraction", "ground_normal_n", "ground_friction_n", "x", "z"):
        assert r[k] == j[k], k
    assert "immersed_fraction" not in lh.swim(lh.Model.amphibot3(), duration=1)
