#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""A speed map of AmphiBot III (paper 5.3.1): cruising speed over wave frequency x amplitude at
one number of waves, from lighthill.sweep, as a PNG. Gaits beyond the servo torque limit are
marked with a cross.

    python3 examples/python/speed_map.py speed_map.png            # 4 x 5 gaits, 10 s each
    python3 examples/python/speed_map.py --quick speed_map.png    # 2 x 2 gaits, 2 s each
"""
import argparse

import _path  # noqa: F401
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import lighthill as lh  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("png", help="output image (PNG)")
    ap.add_argument("--waves", type=float, default=0.5, help="number of waves k (default 0.5)")
    ap.add_argument("--model", help="model file (default: the built-in AmphiBot III)")
    ap.add_argument("--threads", type=int, default=None, help="worker threads (default: all)")
    ap.add_argument("--quick", action="store_true", help="a 2 x 2 grid of 2 s runs")
    a = ap.parse_args()
    model = lh.Model.load(a.model) if a.model else lh.Model.amphibot3()
    if a.quick:
        freq, amp, duration = [0.8, 1.0], [25.0, 35.0], 2.0
    else:
        freq, amp, duration = [0.4, 0.6, 0.8, 1.0], [25.0, 30.0, 35.0, 40.0, 45.0], 10.0
    s = lh.sweep(model, freq=freq, amp_deg=amp, waves=[a.waves], turn=[0.0], duration=duration,
                 stop_distance=5.0, threads=a.threads)
    shape = (len(freq), len(amp))  # rows in grid order: freq outermost
    speed = s["speed_mps"].reshape(shape)
    limited = s["torque_limited"].reshape(shape)  # bool

    fig, ax = plt.subplots(figsize=(6, 4.5))
    im = ax.pcolormesh(amp, freq, speed, shading="nearest", cmap="viridis")
    fig.colorbar(im, ax=ax, label="cruising speed (m/s)")
    for i, f in enumerate(freq):
        for j, A in enumerate(amp):
            ax.text(A, f, "%.2f" % speed[i, j], ha="center", va="center", color="w", fontsize=8)
            if limited[i, j]:
                ax.plot(A, f, "rx", ms=14, mew=1)
    ax.set_xlabel("amplitude A (deg)")
    ax.set_ylabel("frequency $\\nu$ (Hz)")
    ax.set_title("%s, k = %g (x: beyond the servo limit %g N m)"
                 % (model.name, a.waves, model.torque_limit), fontsize=9)
    fig.tight_layout()
    fig.savefig(a.png, dpi=110)
    best = int(np.nanargmax(s["speed_mps"]))
    print("speed map of %d gaits -> %s; fastest: %g Hz, %g deg: %.4f m/s" % (
        len(s["status"]), a.png, s["freq_hz"][best], s["amp_deg"][best], s["speed_mps"][best]))


if __name__ == "__main__":
    main()
