#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Steps per second of lighthill.envs (docs/envs.md, Speed): SwimEnv and VectorSwimEnv with
n robots, AmphiBot III, task cruise, gait actions (and torque actions), dt = 5e-4 s and
frame_skip = 40 (one env step = 20 ms of swimming), random actions; against the simulator
stepped bare (Simulation.step(dt, 40)). Best of --repeats runs of --steps env steps, timed in
the process's CPU time (time.process_time: on a shared machine the wall-clock time varies with
the others' load; --wall for wall-clock time).

    PYTHONPATH=python python3 bench/env_speed.py
    PYTHONPATH=python python3 bench/env_speed.py --n 1 16 --steps 300
"""
import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import lighthill as lh  # noqa: E402
from lighthill.envs import SwimEnv, VectorSwimEnv  # noqa: E402


CLOCK = time.process_time


def best(f, repeats):
    out = []
    for _ in range(repeats):
        t0 = CLOCK()
        f()
        out.append(CLOCK() - t0)
    return min(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, nargs="+", default=[1, 16], help="vector sizes")
    ap.add_argument("--steps", type=int, default=500, help="env steps a run")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--frame-skip", type=int, default=40)
    ap.add_argument("--wall", action="store_true", help="wall-clock time instead of CPU time")
    a = ap.parse_args()
    global CLOCK
    if a.wall:
        CLOCK = time.perf_counter
    fs, dt, steps = a.frame_skip, 5e-4, a.steps
    sim = lh.Simulation(lh.Model.amphibot3())
    t = best(lambda: sim.step(dt, fs * steps), a.repeats)
    print("%-34s %10s %14s %12s" % ("", "env steps/s", "robot-steps/s", "x real time"))
    ctl = fs * dt

    def row(name, t, robots):
        sps = steps / t
        print("%-34s %10.0f %14.0f %12.0f" % (name, sps, sps * robots, sps * robots * ctl))

    row("bare Simulation.step(dt, %d)" % fs, t, 1)
    for action in ("gait", "torque"):
        env = SwimEnv("cruise", action=action, frame_skip=fs, episode_steps=10 ** 9)
        env.reset(seed=0)
        acts = np.random.default_rng(0).uniform(-1, 1, (steps,) + env.action_space.shape)

        def run():
            for k in range(steps):
                env.step(acts[k])
        row("SwimEnv (%s)" % action, best(run, a.repeats), 1)
        for n in a.n:
            v = VectorSwimEnv(n, "cruise", action=action, frame_skip=fs, episode_steps=10 ** 9)
            v.reset(seed=0)
            acts = np.random.default_rng(0).uniform(-1, 1, (steps,) + v.action_space.shape)

            def runv():
                for k in range(steps):
                    v.step(acts[k])
            row("VectorSwimEnv(%d) (%s)" % (n, action), best(runv, a.repeats), n)


if __name__ == "__main__":
    main()
