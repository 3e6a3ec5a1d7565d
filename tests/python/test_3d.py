"""A 3-D model from Python (docs/3d.md): the 7-entry pose and 6-entry twist views, the unit
quaternion after steps, the planar model's views unchanged."""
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
