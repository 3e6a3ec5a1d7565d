#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""lighthill.envs against MuJoCo's three-link Swimmer, per simulated second of swimming
(docs/envs.md, Against MuJoCo's Swimmer): env steps per second and simulated seconds per second
of CPU time ("x real time") of

- MuJoCo 2.2.2 stepping bench/mujoco_swimmer3.xml (three capsules on a planar root, two motors,
  the inertia-box viscous fluid; RK4) through its C library, in C (build/bench_mujoco_swimmer,
  built by CMake where MuJoCo is found): at the control suites' step (dt = 0.01 s, an action
  every 4 steps) and at lighthill's (dt = 5e-4 s, an action every 40 steps), a travelling sine
  wave on the motors; no Python in the loop (Gymnasium's MuJoCo environments add their Python
  per env step on top);
- lighthill's three-link swimmer (bench/swimmer3.json: two direct-drive modules and a tail, the
  paper's fluid forces) and AmphiBot III (7 series-elastic modules, 14 joints): the bare
  Simulation.step(5e-4, 40), SwimEnv and VectorSwimEnv(n) on task cruise with random gait
  actions, dt = 5e-4 s, frame_skip 40 (an env step is 20 ms of swimming); AmphiBot III also
  at dt = 5e-3 s, frame_skip 4 (its cruising speed within 4e-5 of dt = 5e-4's; the three-link
  swimmer, light and direct-driven, diverges there).

Each row runs at least --sim-s simulated seconds of robots (at least 10 env steps), best of
--repeats, in the process's CPU time (steadier than wall-clock time on a shared machine; --wall
for wall-clock time, MuJoCo's program reports both).

    PYTHONPATH=python python3 bench/swimmer_vs_mujoco.py
    PYTHONPATH=python python3 bench/swimmer_vs_mujoco.py --n 1 16 256 --sim-s 60 --repeats 5
"""
import argparse
import json
import math
import os
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "python"))
import lighthill as lh  # noqa: E402
from lighthill.envs import SwimEnv, VectorSwimEnv  # noqa: E402

DT, FRAME_SKIP = 5e-4, 40


def mujoco_rows(exe, sim_s, repeats, wall):
    """MuJoCo's rows: (name, env steps/s, robots, x real time), or a note why there are none."""
    if not (exe and os.path.isfile(exe) and os.access(exe, os.X_OK)):
        return [], ("MuJoCo: %s not found (CMake builds it where MuJoCo's library and header "
                    "are found: Debian libmujoco-dev)" % exe)
    xml = os.path.join(HERE, "mujoco_swimmer3.xml")
    rows = []
    for dt, k in ((0.01, 4), (DT, FRAME_SKIP)):
        p = subprocess.run([exe, xml, "--dt", repr(dt), "--frame-skip", str(k), "--duration",
                            repr(max(sim_s, 10 * k * dt)), "--repeat", str(repeats)],
                           capture_output=True, text=True, timeout=600)
        if p.returncode != 0:
            raise SystemExit("%s failed (exit %d): %s" % (exe, p.returncode, p.stderr.strip()))
        r = json.loads(p.stdout)
        t = r["wall_s"] if wall else r["cpu_s"]
        rows.append(("MuJoCo %s swimmer3, RK4 dt %g, %d steps/action (C loop)"
                     % (r["mujoco"], dt, k), r["steps"] / k / t, 1, r["sim_s"] / t,
                     1e6 * t / r["steps"]))
    return rows, None


def best(f, repeats, clock):
    out = []
    for _ in range(repeats):
        t0 = clock()
        f()
        out.append(clock() - t0)
    return min(out)


def lighthill_rows(name, model, ns, sim_s, repeats, clock, dt=DT, frame_skip=FRAME_SKIP):
    ctl = frame_skip * dt
    rows = []
    steps = max(10, int(math.ceil(sim_s / ctl)))
    sim = lh.Simulation(model)
    t = best(lambda: sim.step(dt, frame_skip * steps), repeats, clock)
    rows.append(("%s, bare Simulation.step(%g, %d)" % (name, dt, frame_skip), steps / t, 1,
                 steps * ctl / t, 1e6 * t / (steps * frame_skip)))
    for n in [None] + list(ns):
        k = max(10, int(math.ceil(sim_s / (ctl * (n or 1)))))
        if n is None:
            env = SwimEnv("cruise", action="gait", model=model, dt=dt, frame_skip=frame_skip,
                          episode_steps=10 ** 9)
        else:
            env = VectorSwimEnv(n, "cruise", action="gait", model=model, dt=dt,
                                frame_skip=frame_skip, episode_steps=10 ** 9)
        env.reset(seed=0)
        acts = np.random.default_rng(0).uniform(-1, 1, (k,) + env.action_space.shape)

        def run():
            for i in range(k):
                env.step(acts[i])
        t = best(run, repeats, clock)
        robots = n or 1
        rows.append(("%s, %s" % (name, "SwimEnv" if n is None else "VectorSwimEnv(%d)" % n),
                     k / t, robots, k * robots * ctl / t, 1e6 * t / (k * robots * frame_skip)))
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, nargs="+", default=[1, 16, 256], help="vector sizes")
    ap.add_argument("--sim-s", type=float, default=40.0,
                    help="simulated robot-seconds a run (default 40)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--mujoco-bin", default=os.path.join(HERE, "..", "build",
                                                         "bench_mujoco_swimmer"))
    ap.add_argument("--no-amphibot", action="store_true", help="the three-link swimmers only")
    ap.add_argument("--wall", action="store_true", help="wall-clock time instead of CPU time")
    ap.add_argument("--quick", action="store_true", help="--sim-s 1 --repeats 1 --n 1 4")
    a = ap.parse_args()
    if a.quick:
        a.sim_s, a.repeats, a.n = 1.0, 1, [1, 4]
    if a.sim_s <= 0 or a.repeats < 1 or any(n < 1 for n in a.n):
        ap.error("--sim-s > 0, --repeats >= 1, --n >= 1")
    clock = time.perf_counter if a.wall else time.process_time
    rows, note = mujoco_rows(os.path.normpath(a.mujoco_bin), a.sim_s, a.repeats, a.wall)
    rows += lighthill_rows("lighthill swimmer3", lh.Model.load(os.path.join(HERE,
                                                                           "swimmer3.json")),
                           a.n, a.sim_s, a.repeats, clock)
    if not a.no_amphibot:
        ab = lh.Model.amphibot3()
        rows += lighthill_rows("lighthill AmphiBot III", ab, a.n, a.sim_s, a.repeats, clock)
        # the coarsest step that gives AmphiBot III's speed (docs/integrators.md): 5e-3 s
        rows += lighthill_rows("lighthill AmphiBot III dt 5e-3", ab, a.n, a.sim_s, a.repeats,
                               clock, dt=5e-3, frame_skip=4)
    print("| %s | env steps/s | robot-steps/s | x real time | µs per integrator step |"
          % ("wall-clock time" if a.wall else "CPU time"))
    print("|---|---|---|---|---|")
    for name, sps, robots, xrt, us in rows:
        print("| %s | %.0f | %.0f | %.0f | %.2f |" % (name, sps, sps * robots, xrt, us))
    if note:
        print(note)


if __name__ == "__main__":
    main()
