#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""A gait search: the frequency and amplitude that maximise AmphiBot III's cruising speed while
the peak motor torque stays within the servo limit (0.57 N m), by Nelder-Mead
(scipy.optimize.minimize) over lighthill.swim. Gaits beyond the limit are penalised in
proportion to the excess; gaits lighthill refuses count as very bad.

    python3 examples/python/gait_search.py
    python3 examples/python/gait_search.py --quick
"""
import argparse

import _path  # noqa: F401
import numpy as np
from scipy.optimize import minimize

import lighthill as lh


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--waves", type=float, default=0.5, help="number of waves k, fixed")
    ap.add_argument("--evals", type=int, default=40, help="most objective evaluations")
    ap.add_argument("--duration", type=float, default=6.0, help="each run, s")
    ap.add_argument("--quick", action="store_true", help="8 evaluations of 3 s runs")
    a = ap.parse_args()
    if a.quick:
        a.evals, a.duration = 8, 3.0
    model = lh.Model.amphibot3()
    limit = model.torque_limit
    seen = []

    def objective(x):
        freq, amp = float(x[0]), float(x[1])
        if not (0.2 <= freq <= 2.0 and 5.0 <= amp <= 60.0):
            return 10.0
        try:
            r = lh.swim(model, lh.Gait(freq=freq, amp_deg=amp, waves=a.waves),
                        duration=a.duration)
        except (lh.GaitError, lh.DivergedError):
            return 10.0
        if not np.isfinite(r.speed_mps):
            return 10.0
        excess = max(0.0, r.max_motor_torque_nm - limit)
        seen.append((freq, amp, r.speed_mps, r.max_motor_torque_nm))
        print("  nu = %.3f Hz  A = %5.2f deg: %.4f m/s, peak torque %.3f N m%s" % (
            freq, amp, r.speed_mps, r.max_motor_torque_nm, "  (over the limit)" if excess else ""))
        return -r.speed_mps + 5.0 * excess

    res = minimize(objective, x0=[0.8, 25.0], method="Nelder-Mead",
                   options=dict(maxfev=a.evals, initial_simplex=[[0.8, 25.0], [1.0, 25.0],
                                                                 [0.8, 32.0]]))
    ok = [s for s in seen if s[3] <= limit]
    if ok:
        f, A, v, tq = max(ok, key=lambda s: s[2])
        print("best within the servo limit (%d evaluations): nu = %.3f Hz, A = %.2f deg, "
              "k = %g: %.4f m/s, peak torque %.3f N m" % (res.nfev, f, A, a.waves, v, tq))
    else:
        print("no gait within the servo limit in %d evaluations" % res.nfev)


if __name__ == "__main__":
    main()
