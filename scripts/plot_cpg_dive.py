#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The figure of the CPG transient from level swimming to a dive (docs/3d.md, CPG for every
motor), in the manner of Fig. 13: the CSV of examples/python/cpg_dive.py (t, z, pitch,
r_pitch_motor), the first pitch motor's angle, the head's pitch and the depth against time, the
CPG command marked. Runs the example first when the CSV is missing.

    python3 scripts/plot_cpg_dive.py [OUTDIR]
"""
import csv
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

here = os.path.dirname(os.path.abspath(__file__))
out = sys.argv[1] if len(sys.argv) > 1 else "out"
os.makedirs(out, exist_ok=True)
path = os.path.join(out, "cpg_dive.csv")
switch = 10.0  # the example's default --switch, s
if not os.path.exists(path):
    subprocess.run([sys.executable, os.path.join(here, "..", "examples", "python", "cpg_dive.py"),
                    "--out", path], check=True)
rows = list(csv.DictReader(open(path)))
t = [float(r["t"]) for r in rows]
cols = [("r_pitch_motor", "first pitch motor r (deg)", 180 / 3.141592653589793),
        ("pitch", "head pitch (deg)", 180 / 3.141592653589793), ("z", "depth z (m)", 1.0)]
fig, axs = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
for ax, (key, label, sc) in zip(axs, cols):
    ax.plot(t, [float(r[key]) * sc for r in rows], lw=0.8, color="tab:blue")
    ax.axvline(switch, color="tab:red", lw=0.8, ls="--")
    ax.set_ylabel(label)
    ax.grid(alpha=0.3)
axs[0].set_title("eel3d, CPG on every motor: pitch chain offset 0 -> 1 deg at t = %g s" % switch)
axs[-1].set_xlabel("t (s)")
fig.tight_layout()
png = os.path.join(out, "cpg_dive.png")
fig.savefig(png, dpi=110)
print("wrote", png)
