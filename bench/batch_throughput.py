#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Robot-steps per second of lighthill.Batch (docs/python.md, Batch) against lh_run_batch, the
sweeps' batched runs that `lighthill bench` times (LH_BATCH_WIDTH robots in lockstep, with
observables and metrics every step), in one process on one machine: --robots robots (default
256) of AmphiBot III (or --model), gaits of nearby frequencies, RK4 at dt = 5e-4 s, Batch.step(dt,
--per-call) called until --duration simulated seconds; lh_run_batch runs the same gaits for the
same duration, LH_BATCH_WIDTH at a time. One thread each (--threads for the Batch's workers; the
reference stays on one), best of --repeats, timed in the process's CPU time (time.process_time;
--wall for wall-clock time, which is what counts with several threads).

    PYTHONPATH=python python3 bench/batch_throughput.py
    PYTHONPATH=python python3 bench/batch_throughput.py --control setpoint --robots 64
"""
import argparse
import ctypes
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import lighthill as lh  # noqa: E402
from lighthill import _lib as L  # noqa: E402


def _run_batch_fn():
    f = L.lib.lh_run_batch
    f.restype = ctypes.c_int
    f.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.POINTER(L.lhGait), ctypes.c_int,
                  ctypes.POINTER(L.lhRunOpts), ctypes.POINTER(L.lhExpResult)]
    L.lib.lh_batch_new.restype = ctypes.c_void_p
    L.lib.lh_batch_free.argtypes = [ctypes.c_void_p]
    return f


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--model", help="model file (default: AmphiBot III)")
    ap.add_argument("--robots", type=int, default=256)
    ap.add_argument("--per-call", type=int, default=10, help="steps a Batch.step call")
    ap.add_argument("--duration", type=float, default=1.0, help="simulated s a repeat")
    ap.add_argument("--dt", type=float, default=5e-4)
    ap.add_argument("--threads", type=int, default=1, help="the Batch's workers")
    ap.add_argument("--control", default="gait", choices=("gait", "setpoint", "torque"))
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--wall", action="store_true", help="wall-clock instead of CPU time")
    a = ap.parse_args()
    clock = time.perf_counter if a.wall else time.process_time
    m = lh.Model.load(a.model) if a.model else lh.Model.amphibot3()
    n, dt, k = a.robots, a.dt, a.per_call
    calls = int(round(a.duration / dt / k))
    steps = calls * k
    base = m.default_gait()
    gaits = [base.replace(freq=base.freq * (1 + 0.01 * (i % 4))) for i in range(n)]

    # the reference: lh_run_batch, LH_BATCH_WIDTH robots a call, the same simulated time
    run_batch = _run_batch_fn()
    W = 4
    cg = (L.lhGait * n)(*[g._c() for g in gaits])
    o = L.lh_run_opts_default()
    o.duration, o.dt = steps * dt, dt
    res = (L.lhExpResult * W)()
    B = L.lib.lh_batch_new()
    ref = []
    for _ in range(a.repeats):
        t0 = clock()
        for i in range(0, n, W):
            run_batch(m._p, B, ctypes.cast(ctypes.byref(cg, i * ctypes.sizeof(L.lhGait)),
                                           ctypes.POINTER(L.lhGait)), min(W, n - i),
                      ctypes.byref(o), res)
        ref.append(clock() - t0)
    L.lib.lh_batch_free(B)
    ref_rate = n * steps / min(ref)

    b = lh.Batch(m, n, gait=gaits, threads=a.threads, control=a.control)
    if a.control == "setpoint":
        b.ctrl = 0.1
    elif a.control == "torque":
        b.tau = 0.01
    got = []
    for _ in range(a.repeats):
        b.reset()
        t0 = clock()
        for _ in range(calls):
            b.step(dt, k)
        got.append(clock() - t0)
        assert np.all(b.status == 0), b.messages
    rate = n * steps / min(got)
    what = "wall" if a.wall else "CPU"
    print("model %s, %d robots, dt %g s, %d steps (%g simulated s), best of %d, %s time"
          % (m.name, n, dt, steps, steps * dt, a.repeats, what))
    print("  lh_run_batch (1 thread, %d lanes, observables and metrics): %.4g robot-steps/s"
          % (W, ref_rate))
    print("  Batch.step(dt, %d), control %s, threads %d: %.4g robot-steps/s = %.1f%% of "
          "lh_run_batch" % (k, a.control, a.threads, rate, 100 * rate / ref_rate))


if __name__ == "__main__":
    main()
