# SPDX-License-Identifier: MIT
"""models/amphibot3_amphibious.json and examples/python/go_ashore.py (docs/3d.md, Going
ashore): the robot swims to the beach, the ground lifts it, its head leaves the water, the gait
switches to the crawl, and the crawl (not the swimming wave) brings the whole body out."""
import os
import sys

import pytest

import lighthill as lh

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "examples", "python"))

import go_ashore  # noqa: E402

DT = 1e-3  # the coarsest step the contact allows: lh_ground_dt, mu_t g / v_slip = 981 1/s


def test_model_is_amphibious():
    m = lh.Model.load(go_ashore.MODEL)
    assert m.surface == pytest.approx(0.05)
    assert m.has_ground


@pytest.fixture(scope="module")
def mission():
    return go_ashore.go_ashore(dt=DT, duration=25.0)


def test_touch_down_then_switch_then_out(mission):
    ev = mission
    # neutral and level, the head stays at z = 0 in open water: only the ground lifts it
    assert ev["touch"] is not None and 3.0 < ev["touch"] < 8.0
    # the swim before the beach is level to 1e-6 m
    assert max(abs(z) for t, x, z in ev["track"] if t < 3.0) < 1e-6
    assert ev["switch"] is not None and ev["touch"] < ev["switch"] < ev["touch"] + 3.0
    assert ev["stop"] is not None and ev["stop"] > ev["switch"]
    # out of the water and up the beach (towards -x), resting above the surface
    assert ev["z"] > ev["surface"] + 0.1
    assert ev["x"] < -3.5


def test_swimming_wave_does_not_go_ashore():
    """The same run without the switch (the crawl is the swimming wave): it beaches with its
    tail in the water and never stops."""
    ev = go_ashore.go_ashore(dt=DT, duration=15.0, crawl_waves=0.5, crawl_amp_deg=25.0)
    assert ev["switch"] is not None
    assert ev["stop"] is None
    assert ev["z"] < 0.12
