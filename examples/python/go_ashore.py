#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Going ashore: AmphiBot III of models/amphibot3_amphibious.json swims (the model's gait, one
half wave along the body, k = 0.5) towards a 10 degree beach, touches the slope, and when its
head leaves the water (head z above the surface) switches to a crawling wave (k = 1, 40 deg):
the swimming wave is too short to crawl (docs/conventions.md, Ground contact). Once the whole
body is out of the water (the belly of every midline vertex above the surface), or after
--max-distance metres, the amplitude is set to 0 and the robot rests on the slope. Prints the
times of touch-down, of the switch and of the stop and the final position; writes a PNG of the
head's x-z track with the surface and the beach (docs/3d.md, Going ashore).

    python3 examples/python/go_ashore.py --png go_ashore.png
    python3 examples/python/go_ashore.py --quick
"""
import argparse
import json
import math
import os
import sys

import _path  # noqa: F401

import lighthill as lh

HERE = os.path.dirname(os.path.abspath(__file__))
MODEL = os.path.join(HERE, "..", "..", "models", "amphibot3_amphibious.json")
# A neutrally buoyant, level robot with yaw joints only keeps its head at z = 0 (to 1e-12 m)
# in the water: only the ground lifts it, so a head 1 mm up is the touch-down.
TOUCH_Z = 1e-3


def go_ashore(path=MODEL, dt=5e-4, duration=30.0, crawl_waves=1.0, crawl_amp_deg=40.0,
              max_distance=10.0, rest=2.0, every=10):
    """Run the mission; returns a dict of the event times (s, None if not reached), the final
    head position and the head track [(t, x, z)] every `every` steps."""
    with open(path) as f:
        spec = json.load(f)
    half_h = 0.5 * spec["segment"]["height"]
    model = lh.Model.load(path)
    surface = model.surface
    swim = model.default_gait()
    crawl = swim.replace(waves=crawl_waves, amp_deg=crawl_amp_deg)
    sim = lh.Simulation(model, swim)
    ev = {"touch": None, "switch": None, "stop": None}
    track = [(0.0, 0.0, 0.0)]
    x0 = float(sim.pose[0])
    n = int(round(duration / (dt * every)))
    for _ in range(n):
        sim.step(dt, n=every)
        t, x, z = sim.time, float(sim.pose[0]), float(sim.pose[2])
        track.append((t, x, z))
        if ev["touch"] is None and z > TOUCH_Z:
            ev["touch"] = t
        if ev["switch"] is None and z > surface:  # the head leaves the water
            ev["switch"] = t
            sim.gait = crawl
        if ev["switch"] is not None and ev["stop"] is None:
            zs = sim.midline3d()[2]
            if min(zs) - half_h > surface or abs(x - x0) > max_distance:
                ev["stop"] = t
                sim.gait = crawl.replace(amp_deg=0.0)
        if ev["stop"] is not None and t >= ev["stop"] + rest:
            break
    ev.update(t=sim.time, x=float(sim.pose[0]), y=float(sim.pose[1]), z=float(sim.pose[2]),
              track=track, surface=surface, env=spec["environment"])
    return ev


def plot(ev, png):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    env = ev["env"]
    s = math.radians(env["ground_slope_deg"])
    d = math.radians(env.get("ground_slope_dir_deg", 0.0))
    xs = [p[1] for p in ev["track"]]
    lo, hi = min(xs + [0.0]) - 0.5, max(xs + [0.0]) + 1.0
    # the ground's height on the line y = 0: z + tan S (x cos D) rising towards D
    gz = [env["ground_z"] + math.tan(s) * x * math.cos(d) for x in (lo, hi)]
    fig, ax = plt.subplots(figsize=(8, 3.5))
    ax.fill_between([lo, hi], gz, [min(gz) - 0.1] * 2, color="tan", label="beach")
    ax.axhline(ev["surface"], color="tab:blue", lw=1, label="surface")
    ax.plot(xs, [p[2] for p in ev["track"]], "k", lw=1.2, label="head")
    for key, mark in (("touch", "o"), ("switch", "s"), ("stop", "^")):
        if ev[key] is not None:
            p = min(ev["track"], key=lambda r: abs(r[0] - ev[key]))
            ax.plot(p[1], p[2], mark, label="%s %.1f s" % (key, ev[key]))
    ax.set_xlim(lo, hi)
    ax.set_ylim(min(gz[0], gz[1], -0.1), max(p[2] for p in ev["track"]) + 0.1)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.set_title("AmphiBot III going ashore (head track)")
    ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    fig.savefig(png, dpi=110)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--model", default=MODEL, help="model file (default the amphibious AmphiBot)")
    ap.add_argument("--duration", type=float, default=40.0, help="longest run, s")
    ap.add_argument("--dt", type=float, default=5e-4, help="time step, s")
    ap.add_argument("--max-distance", type=float, default=10.0,
                    help="stop after the head has gone this far from its start, m")
    ap.add_argument("--png", default=None, help="PNG of the head's x-z track")
    ap.add_argument("--quick", action="store_true", help="a coarse step (the tests')")
    a = ap.parse_args()
    if a.quick:
        a.dt = 1e-3
    ev = go_ashore(a.model, dt=a.dt, duration=a.duration, max_distance=a.max_distance)
    fmt = lambda v: "never" if v is None else "%.2f s" % v  # noqa: E731
    print("touch-down (head lifted by the beach): %s" % fmt(ev["touch"]))
    print("gait switch (head out of the water):   %s" % fmt(ev["switch"]))
    print("stop (body out of the water):          %s" % fmt(ev["stop"]))
    print("final position at %.2f s: x %.3f m, y %.3f m, z %.3f m (surface %.3f m)"
          % (ev["t"], ev["x"], ev["y"], ev["z"], ev["surface"]))
    if a.png:
        plot(ev, a.png)
        print("wrote", a.png)
    return 0 if ev["stop"] is not None else 1


if __name__ == "__main__":
    sys.exit(main())
