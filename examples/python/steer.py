#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Closed-loop steering from Python: AmphiBot III swims to a goal point. Once per period the
heading (the direction of the head's displacement over that period) is compared with the bearing
of the goal, and the gait's turning offset alpha is set from the heading error (a proportional
law, saturated). lighthill steps the simulation; this script only decides alpha.

    python3 examples/python/steer.py --goal -3 2
    python3 examples/python/steer.py --quick
"""
import argparse
import math

import _path  # noqa: F401
import numpy as np

import lighthill as lh


def wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--goal", type=float, nargs=2, default=[-3.0, 2.0], metavar=("X", "Y"),
                    help="goal point in the earth frame, m (default -3 2; the robot starts at "
                         "the origin heading along -x)")
    ap.add_argument("--gain", type=float, default=0.25, help="alpha per rad of heading error")
    ap.add_argument("--max-turn", type=float, default=0.3, help="saturation of |alpha|")
    ap.add_argument("--tolerance", type=float, default=0.2, help="stop this close to the goal, m")
    ap.add_argument("--time", type=float, default=30.0, help="give up after this long, s")
    ap.add_argument("--quick", action="store_true", help="a near goal and at most 8 s")
    a = ap.parse_args()
    if a.quick:
        a.goal, a.time = [-2.0, 1.0], 8.0
    model = lh.Model.amphibot3()
    gait = lh.Gait(freq=1.0, amp_deg=30.0, waves=0.5)
    sim = lh.Simulation(model, gait)
    dt = 5e-4
    steps = int(round(gait.period / dt))
    chunk = max(1, steps // 20)  # check the distance 20 times a period
    goal = np.array(a.goal)
    last = sim.pose[:2].copy()  # head position at the start of the period
    dist = float(np.hypot(*(goal - last)))
    k = 0
    while sim.time < a.time and dist > a.tolerance:
        sim.step(dt, chunk)
        k += chunk
        p = sim.pose[:2]  # a live view of the state: the head position now
        dist = float(np.hypot(*(goal - p)))
        if k < steps:
            continue
        k = 0  # a period is over: steer
        move = p - last
        last = p.copy()
        heading = math.atan2(move[1], move[0])
        bearing = math.atan2(goal[1] - p[1], goal[0] - p[0])
        err = wrap(bearing - heading)
        # alpha > 0 turns clockwise (right): turn towards a goal on the left with alpha < 0
        turn = float(np.clip(-a.gain * err, -a.max_turn, a.max_turn))
        sim.gait = sim.gait.replace(turn=turn)
        print("t = %5.2f s  head (%+.3f, %+.3f) m  heading error %+6.1f deg  alpha %+.3f  "
              "distance %.3f m" % (sim.time, p[0], p[1], math.degrees(err), turn, dist))
    print("final distance to the goal (%g, %g): %.3f m after %.1f s" % (goal[0], goal[1], dist,
                                                                      sim.time))


if __name__ == "__main__":
    main()
