#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The figure of scripts/dive3d.sh: the 3-D head paths of the eel diving, level and climbing
(matplotlib 3-D) and their depth z against time, from the documented swim CSV columns (t, x, y,
z, pitch; docs/file-formats.md). Prints the steady depth rates (last 10 s).

    python3 scripts/plot_dive3d.py OUTDIR
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

out = sys.argv[1] if len(sys.argv) > 1 else "out"
runs = [("dive", "pitch offset +1 deg", "tab:blue"), ("level", "no offset", "tab:green"),
        ("climb", "pitch offset -1 deg", "tab:red")]
fig = plt.figure(figsize=(11, 4.6))
ax3 = fig.add_subplot(1, 2, 1, projection="3d")
axz = fig.add_subplot(1, 2, 2)
for name, label, col in runs:
    rows = list(csv.DictReader(open(os.path.join(out, "dive3d_%s.csv" % name))))
    t = [float(r["t"]) for r in rows]
    x, y, z = ([float(r[k]) for r in rows] for k in ("x", "y", "z"))
    ax3.plot(x, y, z, color=col, lw=1, label=label)
    axz.plot(t, z, color=col, label=label)
    t1 = t[-1]
    i0 = min(range(len(t)), key=lambda i: abs(t[i] - (t1 - 10)))
    rate = (z[-1] - z[i0]) / (t1 - t[i0])
    print("%-5s depth rate over the last 10 s: %+.4f m/s, final z %+.3f m, pitch %+.3f rad"
          % (name, rate, z[-1], float(rows[-1]["pitch"])))
ax3.set_xlabel("x (m)")
ax3.set_ylabel("y (m)")
ax3.set_ylim(-3, 3)  # the lateral wave is +-0.1 m: a common scale shows the glide
ax3.set_zlabel("z (m)")
ax3.set_title("eel3d head paths, 40 s")
ax3.legend(fontsize=8)
axz.set_xlabel("t (s)")
axz.set_ylabel("depth z (m)")
axz.set_title("depth against time")
axz.grid(alpha=0.3)
axz.legend(fontsize=8)
fig.tight_layout()
path = os.path.join(out, "dive3d.png")
fig.savefig(path, dpi=110)
print("wrote", path)
