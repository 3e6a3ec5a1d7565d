#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""From level swimming to a dive by one CPG command: the eel of models/eel3d.json swims level
with the CPG (23) driving every motor, each axis its own chain (docs/3d.md, CPG for every
motor); at t_switch the pitch chain's offset is set from 0 to --offset degrees, and the CPG's
amplitude dynamics carry the pitch motors smoothly to their new bend: the eel noses down and
glides into a steady dive. Writes the time series (t, z, pitch, the pitch motors' set point) as
CSV for scripts/plot_cpg_dive.py and prints the depth rate before and after.

    python3 examples/python/cpg_dive.py --out cpg_dive.csv
    python3 examples/python/cpg_dive.py --quick
"""
import argparse
import csv
import math
import os

import _path  # noqa: F401

import lighthill as lh

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--offset", type=float, default=1.0,
                    help="pitch offset of the CPG's pitch chain after the switch, deg "
                         "(default 1: dives; < 0 climbs)")
    ap.add_argument("--switch", type=float, default=10.0, help="time of the command, s")
    ap.add_argument("--duration", type=float, default=30.0, help="length of the run, s")
    ap.add_argument("--out", default=None, help="CSV of the time series (every 10 ms)")
    ap.add_argument("--quick", action="store_true", help="a short run (the tests')")
    a = ap.parse_args()
    if a.quick:
        a.switch, a.duration = 3.0, 8.0
    model = lh.Model.load(os.path.join(HERE, "..", "..", "models", "eel3d.json"))
    base = model.default_gait()
    level = base.replace(cpg=True, cpg_pitch_offset_deg=0.0)  # each axis its own CPG chain
    dive = level.replace(cpg_pitch_offset_deg=a.offset)  # the one command
    sim = lh.Simulation(model, level)
    pitch_motor = [j for j in range(1, model.njnt + 1) if model.joint_axis(j)[1] > 0.5][0]
    dt, every = 5e-4, 20
    rows, z_at = [], {}
    n = int(round(a.duration / dt))
    for k in range(n + 1):
        t = k * dt
        if k == int(round(a.switch / dt)):
            sim.gait = dive
        if k % every == 0:
            pose = sim.head_pose()
            rows.append((t, pose.pos[2], pose.pitch, float(sim.r[pitch_motor - 1])))
            z_at[round(t, 6)] = pose.pos[2]
        if k < n:
            sim.step(dt)

    def rate(t0, t1):
        return (z_at[round(t1, 6)] - z_at[round(t0, 6)]) / (t1 - t0)

    before = rate(a.switch - 2, a.switch)
    after = rate(a.duration - 2, a.duration)
    print("level, CPG pitch offset 0: depth rate %+.4f m/s (the 2 s before the switch)" % before)
    print("after the command (offset %+g deg): depth rate %+.4f m/s (the last 2 s), final pitch "
          "%+.3f rad" % (a.offset, after, rows[-1][2]))
    if a.out:
        with open(a.out, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["t", "z", "pitch", "r_pitch_motor"])
            w.writerows(("%.6g" % t, repr(z), repr(p), repr(r)) for t, z, p, r in rows)
        print("wrote", a.out)
    if math.isnan(after) or abs(before) > 1e-6 or not (after * a.offset < 0):
        raise SystemExit("the switch did not give the dive expected")


if __name__ == "__main__":
    main()
