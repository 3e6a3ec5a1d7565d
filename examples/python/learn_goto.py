#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Learn to swim to a point: an evolution strategy (OpenAI-ES, written here in numpy) trains a
linear policy for lighthill.envs' "goto" task on the vector environment, then writes the
learning curve (PNG) and an animation of the learned policy (GIF). docs/envs.md shows both.

The policy maps four features of the observation, the target's direction in the swimming frame
(target_forward_m / d, target_left_m / d), its distance min(d, 3 m) / 3 m and a constant 1, to
the four gait actions (frequency, amplitude, waves, turn; normalised to [-1, 1]) through a 4x4
matrix and tanh: 16 numbers. Each generation evaluates `--pop` perturbed policies (antithetic
pairs theta +- sigma eps) on the same `--episodes` random targets (common random numbers: robot
seeds depend on the generation and the episode, not on the candidate), ranks their returns
(centred ranks), and moves theta with Adam along the estimated gradient. The same batch also
runs the current theta on `--eval` fixed targets (seeds 10000...): the curve's "theta" line, the
return the test compares with its first generation. The robots are split over `--workers`
processes (default 2: two cores), each with its own VectorSwimEnv; the result does not depend
on the split.

    python3 examples/python/learn_goto.py                  # learn_goto.png, learn_goto.gif
    python3 examples/python/learn_goto.py --quick OUT.png OUT.gif
"""
import argparse
import os
import time

import _path  # noqa: F401
import numpy as np

from lighthill.envs import SwimEnv, VectorSwimEnv

NFEAT, NACT = 4, 4
EVAL_SEED = 10000
GIF_TARGET = (1.2, 1.8)  # the animation's target, m (start: the origin, swimming along +x)


def features(env, obs):
    """(n, 4): the target's direction (forward, left) in the swimming frame, min(d, 3) / 3, 1."""
    names = env.observation_names
    f = obs[:, names.index("target_forward_m")]
    l_ = obs[:, names.index("target_left_m")]
    d = obs[:, names.index("target_distance_m")]
    inv = 1.0 / np.maximum(d, 1e-9)
    return np.stack([f * inv, l_ * inv, np.minimum(d, 3.0) / 3.0, np.ones_like(d)], axis=1)


def act(thetas, feats):
    """Actions (n, 4) in [-1, 1] from policies thetas (n, 16) and features (n, 4)."""
    w = thetas.reshape(-1, NACT, NFEAT)
    return np.tanh(np.einsum("naf,nf->na", w, feats))


def episodes(env, thetas, seeds):
    """One episode of each robot i with policy thetas[i] from seed seeds[i]: the returns (n,)
    (the rewards summed until the robot's episode ends; the vector environment's autoreset
    of the robots that ended first is ignored) and whether each reached its target."""
    obs, _ = env.reset(seed=list(seeds))
    n = env.num_envs
    ret = np.zeros(n)
    alive = np.ones(n, dtype=bool)
    reached = np.zeros(n, dtype=bool)
    while alive.any():
        obs, rew, term, trunc, info = env.step(act(thetas, features(env, obs)).astype(np.float32))
        ret[alive] += rew[alive]
        reached |= alive & info["is_success"]
        alive &= ~(term | trunc)
    return ret, reached


def centred_ranks(x):
    r = np.empty(len(x))
    r[np.argsort(x)] = np.arange(len(x))
    return r / (len(x) - 1) - 0.5


def make_env(n, a):
    return VectorSwimEnv(n, "goto", action="gait", frame_skip=a.frame_skip,
                         episode_steps=int(round(a.episode_s / (a.frame_skip * 5e-4))))


_WORKER = {}


def _worker_init(n, a):
    _WORKER["env"] = make_env(n, a)


def _worker_run(job):
    return episodes(_WORKER["env"], *job)


class Runner:
    """The robots of a generation in one vector environment, or split over `workers` processes
    (each its own VectorSwimEnv of a share of the robots; each robot's episode is the same
    wherever it runs)."""

    def __init__(self, n, a):
        self.n, self.workers = n, max(1, min(a.workers, n))
        if self.workers == 1:
            self.env = make_env(n, a)
            return
        import multiprocessing as mp
        self.cuts = np.linspace(0, n, self.workers + 1).astype(int)
        sizes = np.diff(self.cuts)
        assert len(set(sizes)) <= 2
        # one pool per share size (shares differ by at most one robot)
        self.pools = [mp.get_context("fork").Pool(1, _worker_init, (int(k), a)) for k in sizes]

    def __call__(self, thetas, seeds):
        if self.workers == 1:
            return episodes(self.env, thetas, seeds)
        c = self.cuts
        jobs = [p.apply_async(_worker_run, ((thetas[c[i]:c[i + 1]], seeds[c[i]:c[i + 1]]),))
                for i, p in enumerate(self.pools)]
        parts = [j.get() for j in jobs]
        return (np.concatenate([r for r, _ in parts]), np.concatenate([s for _, s in parts]))

    def close(self):
        for p in getattr(self, "pools", []):
            p.close()
            p.join()


def train(a):
    rng = np.random.default_rng(a.seed)
    half = a.pop // 2
    n = a.pop * a.episodes + a.eval
    run = Runner(n, a)
    theta = np.zeros(NFEAT * NACT)  # the middle of every gait range, no turn
    m, v = np.zeros_like(theta), np.zeros_like(theta)  # Adam's moments
    curve = []
    t0 = time.process_time()
    w0 = time.time()
    for gen in range(a.generations):
        eps = rng.standard_normal((half, theta.size))
        cand = np.concatenate([theta + a.sigma * eps, theta - a.sigma * eps])  # (pop, 16)
        thetas = np.concatenate([np.repeat(cand, a.episodes, axis=0),
                                 np.tile(theta, (a.eval, 1))])
        ep_seeds = [a.seed * 1000003 + gen * a.episodes + k for k in range(a.episodes)]
        seeds = ep_seeds * a.pop + [EVAL_SEED + k for k in range(a.eval)]
        ret, reached = run(thetas, seeds)
        fit = ret[:a.pop * a.episodes].reshape(a.pop, a.episodes).mean(axis=1)
        ev = ret[a.pop * a.episodes:]
        curve.append((gen, fit.mean(), fit.max(), ev.mean(),
                      reached[a.pop * a.episodes:].mean()))
        print("gen %3d  population mean %7.3f  best %7.3f  theta %7.3f  reached %3.0f%%  "
              "(%.0f s)" % (gen, fit.mean(), fit.max(), ev.mean(), 100 * curve[-1][4],
                               time.time() - w0), flush=True)
        rk = centred_ranks(fit)
        g = (rk[:half] - rk[half:]) @ eps / (a.pop * a.sigma)  # ascent direction
        b1, b2 = 0.9, 0.999
        m = b1 * m + (1 - b1) * g
        v = b2 * v + (1 - b2) * g * g
        mh, vh = m / (1 - b1 ** (gen + 1)), v / (1 - b2 ** (gen + 1))
        theta = theta + a.lr * mh / (np.sqrt(vh) + 1e-8)
    run.close()
    # the final theta on the fixed targets
    env_ev = make_env(a.eval, a)
    ev, reached = episodes(env_ev, np.tile(theta, (a.eval, 1)),
                           [EVAL_SEED + k for k in range(a.eval)])
    curve.append((a.generations, np.nan, np.nan, ev.mean(), reached.mean()))
    cpu, wall = time.process_time() - t0, time.time() - w0
    if a.workers > 1:  # the workers' CPU time too (they have ended: children's times)
        cpu += sum(os.times()[2:4])
    return theta, np.array(curve), cpu, wall


def plot(curve, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.4, 3.6), dpi=100)
    ax.plot(curve[:-1, 0], curve[:-1, 1], label="population mean")
    ax.plot(curve[:-1, 0], curve[:-1, 2], lw=0.8, alpha=0.6, label="best candidate")
    ax.plot(curve[:, 0], curve[:, 3], "k-", label="theta, fixed targets")
    ax.set_xlabel("generation")
    ax.set_ylabel("return (the rewards summed)")
    ax.set_title("OpenAI-ES, linear policy, goto on AmphiBot III")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def animate(theta, a, path, size=240, every=1):
    """The learned policy swimming to GIF_TARGET (SwimEnv's render(), every `every`-th step)."""
    from PIL import Image
    env = SwimEnv("goto", action="gait", frame_skip=a.frame_skip, render_mode="rgb_array",
                  render_size=(size, size), episode_steps=int(round(20.0 / (a.frame_skip * 5e-4))),
                  target=GIF_TARGET, reset_noise=0.0)
    obs, info = env.reset(seed=0)
    frames = [env.render()]
    k = 0
    while True:
        x = features(env, obs[None, :])
        obs, rew, term, trunc, info = env.step(act(theta[None, :], x)[0].astype(np.float32))
        k += 1
        if k % every == 0 or term or trunc:
            frames.append(env.render())
        if term or trunc:
            break
    env.close()
    ims = [Image.fromarray(f).quantize(colors=32) for f in frames]
    ims += [ims[-1]] * 5  # hold the end
    ims[0].save(path, format="GIF", save_all=True, append_images=ims[1:],
                duration=int(round(1000 * every * a.frame_skip * 5e-4)), loop=0)
    return info, k * a.frame_skip * 5e-4


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("png", nargs="?", default="learn_goto.png", help="the learning curve")
    ap.add_argument("gif", nargs="?", default="learn_goto.gif", help="the animation")
    ap.add_argument("--generations", type=int, default=40)
    ap.add_argument("--pop", type=int, default=16, help="candidates a generation (even)")
    ap.add_argument("--episodes", type=int, default=2, help="targets per candidate")
    ap.add_argument("--eval", type=int, default=4, help="fixed targets of the curve's theta")
    ap.add_argument("--sigma", type=float, default=0.3, help="perturbation of the policy")
    ap.add_argument("--lr", type=float, default=0.1, help="Adam's step")
    ap.add_argument("--frame-skip", type=int, default=200,
                    help="RK4 steps of 5e-4 s per action (200: 10 actions a second)")
    ap.add_argument("--episode-s", type=float, default=8.0, help="episode length, s")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2,
                    help="processes stepping the robots (default 2: two cores)")
    ap.add_argument("--quick", action="store_true",
                    help="a few generations of a small population (the test, ~10 s)")
    a = ap.parse_args()
    if a.quick:
        a.generations, a.pop, a.episodes, a.eval, a.episode_s = 4, 8, 1, 2, 6.0
    if a.pop < 2 or a.pop % 2:
        ap.error("--pop: an even number >= 2")
    if a.workers < 1:
        ap.error("--workers: at least 1")
    theta, curve, cpu, wall = train(a)
    print("first generation: theta's return %.3f; after %d generations: %.3f (reached %.0f%%)"
          % (curve[0, 3], a.generations, curve[-1, 3], 100 * curve[-1, 4]))
    print("training: %.1f s CPU, %.1f s wall" % (cpu, wall))
    plot(curve, a.png)
    info, t = animate(theta, a, a.gif, size=160 if a.quick else 240)
    print("animation: %s, target %s %s after %.1f s of swimming" % (
        a.gif, GIF_TARGET, "reached" if info["is_success"] else "not reached", t))
    print("theta = %s" % np.array2string(theta.reshape(NACT, NFEAT), precision=3))
    print("wrote %s (%d bytes), %s (%d bytes)" % (a.png, os.path.getsize(a.png), a.gif,
                                                  os.path.getsize(a.gif)))


if __name__ == "__main__":
    main()
