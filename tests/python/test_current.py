# SPDX-License-Identifier: MIT
"""Currents from Python (docs/conventions.md, Currents): Model.with_current and Model.current,
the model key through with_values and the file, swim's speed_water_mps as the CLI's."""
import json
import math

import numpy as np
import pytest

import lighthill as lh


def test_with_current_and_key():
    m = lh.Model.amphibot3()
    assert not m.is_3d and list(m.current) == [0, 0, 0]
    c = m.with_current([0.12, -0.07])
    assert c.is_3d and list(c.current) == [0.12, -0.07, 0.0]
    assert list(m.current) == [0, 0, 0]  # a new model
    assert c.value("environment.current[1]") == -0.07
    v = c.with_values({"environment.current[2]": 0.03})
    assert list(v.current) == [0.12, -0.07, 0.03]
    j = json.loads(v.with_current(v.current, start="ground").to_json())
    assert j["environment"] == {"current": [0.12, -0.07, 0.03], "start": "ground"}
    assert "environment" not in json.loads(m.to_json())
    for bad in ([0, 200], [0, 0, math.nan], [1, 2, 3, 4]):
        with pytest.raises(lh.ModelError, match="current"):
            m.with_current(bad)
    with pytest.raises(lh.ModelError, match="environment.current"):
        c.with_values({"environment.current[0]": -150})
    with pytest.raises(ValueError, match="start"):
        m.with_current([0.1, 0], start="air")


def test_swim_speed_water(cli):
    m = lh.Model.amphibot3().with_current([0.12, -0.07, 0.03])
    r = lh.swim(m, duration=3)
    j = json.loads(cli("swim", "--current", "0.12,-0.07,0.03", "--duration", 3, "--json"))
    assert r.speed_water_mps == j["speed_water_mps"] and r.speed_mps == j["speed_mps"]
    assert r.z == j["z"] and abs(r.z - 0.09) < 1e-12  # drifting up with the water
    assert "speed_water_mps" not in lh.swim(lh.Model.amphibot3(), duration=3)
    assert np.isfinite(r.speed_water_mps) and abs(r.speed_water_mps - r.speed_mps) > 1e-3
