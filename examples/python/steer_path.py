#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Follow a path with a hand-written feedback law on lighthill.envs' "path" task: AmphiBot III
swims a fixed gait, and 50 times a second a proportional law sets the gait's turning offset
alpha from the bearing of a point half a metre ahead on the path, seen from the head's heading
(the direction of the head's displacement over the last gait period: the head itself swings
with the wave). Writes a PNG of the path, the head's trajectory and a few body outlines.

    python3 examples/python/steer_path.py steer_path.png
    python3 examples/python/steer_path.py --quick out.png
"""
import argparse
import math

import _path  # noqa: F401
import numpy as np

from lighthill.envs import SwimEnv


def wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def s_curve(length, width, n=60):
    """An S: y = width/2 sin(2 pi x / length) for x in [0, length], m."""
    x = np.linspace(0.0, length, n)
    return np.stack([x, 0.5 * width * np.sin(2 * np.pi * x / length)], axis=1)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out", nargs="?", default="steer_path.png", help="the PNG to write")
    ap.add_argument("--gain", type=float, default=0.6, help="alpha per rad of bearing error")
    ap.add_argument("--max-turn", type=float, default=0.5, help="saturation of |alpha|")
    ap.add_argument("--freq", type=float, default=1.0, help="gait frequency, Hz")
    ap.add_argument("--amp", type=float, default=30.0, help="gait amplitude, deg")
    ap.add_argument("--quick", action="store_true", help="a shorter path (a few seconds)")
    a = ap.parse_args()
    path = s_curve(3.0, 1.0) if a.quick else s_curve(6.0, 2.0)
    env = SwimEnv("path", action="gait", normalize=False, path=path, lookahead=0.5,
                  max_cross_track=1.0, episode_steps=3000, reset_noise=0.0,
                  gait_bounds={"turn": (-a.max_turn, a.max_turn)})
    obs, info = env.reset(seed=0)
    names = env.observation_names
    i_f, i_l = names.index("lookahead_forward_m"), names.index("lookahead_left_m")
    period = int(round(1.0 / (a.freq * env.control_dt)))  # env steps per gait period
    heads = [(info["x"], info["y"])]
    bodies = []
    turn, cross = 0.0, []
    while True:
        obs, reward, term, trunc, info = env.step([a.freq, a.amp, 0.5, turn])
        p = np.array([info["x"], info["y"]])
        heads.append(tuple(p))
        cross.append(abs(info["cross_track_m"]))
        if len(heads) % (4 * period) == 0:
            bodies.append(env.simulation.midline())
        if term or trunc:
            break
        # the point ahead on the path, in the earth frame (obs: in the head's swimming frame)
        h = info["heading"]
        f, l = obs[i_f], obs[i_l]
        ahead = p + [f * math.cos(h) - l * math.sin(h), f * math.sin(h) + l * math.cos(h)]
        back = np.array(heads[max(0, len(heads) - 1 - period)])
        move = p - back
        heading = math.atan2(move[1], move[0]) if np.hypot(*move) > 1e-3 else h
        err = wrap(math.atan2(ahead[1] - p[1], ahead[0] - p[0]) - heading)
        # alpha > 0 turns clockwise (right): a point on the left (err > 0) needs alpha < 0
        turn = float(np.clip(-a.gain * err, -a.max_turn, a.max_turn))
    heads = np.array(heads)
    print("%s after %.1f s: progress %.2f of %.2f m, cross-track mean %.3f m, max %.3f m"
          % (info["reason"], info["t_s"], info["progress_m"], info["path_length_m"],
             float(np.mean(cross)), float(np.max(cross))))

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8, 4.2), dpi=100)
    ax.plot(path[:, 0], path[:, 1], color="0.6", lw=6, alpha=0.5, label="path")
    ax.plot(heads[:, 0], heads[:, 1], color="tab:blue", lw=1, label="head")
    for x, y in bodies:
        ax.plot(x, y, color="k", lw=2, alpha=0.6)
        ax.plot(x[0], y[0], "o", color="tab:orange", ms=3)
    ax.plot(*path[-1], "s", color="tab:red", label="end")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.grid(alpha=0.3)
    ax.set_title("AmphiBot III follows a path: proportional law on the turning offset "
                 "(%s, %.1f s)" % (info["reason"], info["t_s"]), fontsize=9)
    ax.legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    fig.savefig(a.out)
    print("wrote %s" % a.out)


if __name__ == "__main__":
    main()
