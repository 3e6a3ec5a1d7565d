#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The cost of Simulation.step() from Python next to the C step cost of `lighthill bench`
(AmphiBot III, RK4, dt = 5e-4 s, the default gait). Best of several repeats of each.

    PYTHONPATH=python python3 scripts/bench_python.py [--cli build/lighthill]
"""
import argparse
import os
import re
import subprocess
import timeit

import lighthill as lh
from lighthill import _lib

ap = argparse.ArgumentParser()
ap.add_argument("--cli", default=os.path.join(os.path.dirname(__file__), "..", "build",
                                              "lighthill"))
ap.add_argument("--repeat", type=int, default=7)
a = ap.parse_args()

sim = lh.Simulation(lh.Model.amphibot3())
sim.step()
f, mp, dp = _lib.lh_step, sim._mp, sim._dp
N = 20000


def best(stmt, number):
    return min(timeit.repeat(stmt, number=number, repeat=a.repeat, globals=globals())) / N * 1e6


one = best("for _ in range(N): sim.step()", 1)
many = best("sim.step(5e-4, N)", 1)
raw = best("for _ in range(N): f(mp, dp, 5e-4)", 1)
out = subprocess.run([a.cli, "bench", "--repeat", str(a.repeat)], capture_output=True,
                     text=True, check=True).stdout
m = re.search(r"stepping only\s+([\d.]+)x real time \(([\d.]+) s wall\)", out)
c_us = float(m.group(2)) / (10.0 / 5e-4) * 1e6
print("C, lighthill bench 'stepping only' (20000 steps): %.2f us/step" % c_us)
print("Python, ctypes lh_step in a bare loop:          %.2f us/step" % raw)
print("Python, sim.step(5e-4, 20000):                  %.2f us/step" % many)
print("Python, sim.step() called 20000 times:          %.2f us/step" % one)
