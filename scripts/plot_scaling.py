#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The figure of docs/performance.md, Scaling: the cost of one RK4 step per module against the
length of the chain, planar and 3-D, from `lighthill bench --scaling --json` (a file, or stdin).

    build/lighthill bench --scaling --repeat 5 --json > scaling.json
    python3 scripts/plot_scaling.py scaling.json docs/scaling.png
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

src = sys.argv[1] if len(sys.argv) > 1 and sys.argv[1] != "-" else None
out = sys.argv[2] if len(sys.argv) > 2 else "docs/scaling.png"
data = json.load(open(src) if src else sys.stdin)
rows = data["scaling"]
n = [r["modules"] for r in rows]
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
for key, label, col in (("planar", "planar kernel", "tab:blue"), ("3d", "3-D path", "tab:red")):
    ax1.loglog(n, [r[key + "_us_per_step"] for r in rows], "o-", color=col, label=label)
    ax2.semilogx(n, [r[key + "_us_per_module_step"] for r in rows], "o-", color=col, label=label)
ax1.loglog(n, [rows[-1]["planar_us_per_step"] * k / n[-1] for k in n], ":", color="gray",
           label="O(n)")
ax1.set_xlabel("modules (AmphiBot-like SEA)")
ax1.set_ylabel("wall time per RK4 step (us)")
ax1.legend()
ax2.set_xlabel("modules (AmphiBot-like SEA)")
ax2.set_ylabel("per module per step (us)")
ax2.set_ylim(bottom=0)
r = data.get("per_module_200_over_20", {})
ax2.set_title("per module, 200 / 20: planar %.2fx, 3-D %.2fx" % (r.get("planar", float("nan")),
                                                                  r.get("3d", float("nan"))),
              fontsize=10)
ax2.legend()
fig.suptitle("lighthill bench --scaling (lighthill %s, dt = %g s, best of %d)"
             % (data.get("version", "?"), data.get("dt", 5e-4), data.get("repeat", 1)),
             fontsize=10)
fig.tight_layout()
fig.savefig(out, dpi=100)
print("wrote", out)
