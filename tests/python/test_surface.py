# SPDX-License-Identifier: MIT
"""The free surface from Python (docs/conventions.md, Free surface): Model.with_surface and
Model.surface, the key in the file, the refusals, and a swim the same as the CLI's --surface."""
import json
import math

import pytest

import lighthill as lh


def test_with_surface_and_key():
    m = lh.Model.amphibot3()
    assert not m.is_3d and m.surface is None
    s = m.with_surface(0.02)
    assert s.is_3d and s.surface == 0.02 and m.surface is None
    assert json.loads(s.to_json())["environment"] == {"surface_z": 0.02}
    assert "environment" not in json.loads(s.with_surface(None).to_json())
    assert not s.with_surface(None).is_3d
    for bad in (2e4, math.inf, math.nan):
        with pytest.raises(lh.ModelError, match="surface_z"):
            m.with_surface(bad)
