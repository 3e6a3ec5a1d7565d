# SPDX-License-Identifier: MIT
"""Environments for learning controllers, in the shape of Gymnasium's API (docs/envs.md).

    from lighthill.envs import SwimEnv, VectorSwimEnv
    env = SwimEnv("goto", action="gait")
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

Tasks: "cruise" (speed along a heading), "goto" (reach a target point), "path" (follow a
polyline), on a planar model (AmphiBot III by default), and "depth" (reach and hold a depth) on a
3-D model (models/eel3d.json by default). Actions: "gait" (frequency, amplitude, waves, turn,
and a 3-D model's pitch offset: the law (21) with new values each step of the environment),
"setpoints" (each motor's set point, rad, then the PD law (22)) or "torque" (each motor's torque,
N m). Every reward term, the observations with their units, termination and autoreset are
documented in docs/envs.md.

Works with Gymnasium when it is installed (the classes then derive from gymnasium.Env and
gymnasium.vector.VectorEnv, the spaces are gymnasium.spaces.Box, and importing this module
registers the ids lighthill/AmphiBotCruise-v0, lighthill/AmphiBotGoto-v0,
lighthill/AmphiBotPath-v0 and lighthill/EelDepth-v0) and without it (a small Box of the same
interface).
"""
import math  # noqa: F401 (the module's names before the split stay)
import numbers
import os  # noqa: F401

import numpy as np

from ._api import Gait, LighthillError, Model, _run_check  # noqa: F401
from ._batch import Batch  # noqa: F401
from ._envs_robots import _Robots  # noqa: F401
from ._envs_spaces import Box, _Box, _gym, _space  # noqa: F401
from ._envs_tasks import (  # noqa: F401 (the tasks' names, re-exported)
    _EPISODE_S, _GAIT_PARAMS, _PITCH_PARAM, _WEIGHTS, ACTIONS, TASKS, _Core, _default_model,
    _number, _pair, _point, _polyline, _wrap)

__all__ = ["SwimEnv", "VectorSwimEnv", "Box", "TASKS", "ACTIONS", "ENV_IDS", "HAVE_GYMNASIUM",
           "make", "make_vec"]

HAVE_GYMNASIUM = _gym is not None
# the registered ids and their keyword arguments (gymnasium.make(id, **more) adds to them)
ENV_IDS = {
    "lighthill/AmphiBotCruise-v0": {"task": "cruise"},
    "lighthill/AmphiBotGoto-v0": {"task": "goto"},
    "lighthill/AmphiBotPath-v0": {"task": "path"},
    "lighthill/EelDepth-v0": {"task": "depth"},
}


# ---- the single environment -------------------------------------------------------------------


class _EnvBase:
    """What gymnasium.Env gives an environment when Gymnasium is not installed: np_random,
    unwrapped, spec, reset(seed=...) seeding, and the context manager."""

    metadata = {"render_modes": ["rgb_array"]}
    render_mode = None
    spec = None
    _np_random = None

    @property
    def np_random(self):
        """The environment's generator (np.random.Generator: PCG64 of a SeedSequence, seeded
        by reset(seed=...); fresh entropy when never seeded)."""
        if self._np_random is None:
            self._np_random = np.random.default_rng()
        return self._np_random

    @np_random.setter
    def np_random(self, rng):
        self._np_random = rng

    @property
    def unwrapped(self):
        """The environment itself (no wrappers)."""
        return self

    def reset(self, *, seed=None, options=None):
        """Seed np_random when a seed is given (Gymnasium's Env.reset)."""
        if seed is not None:
            self._np_random = np.random.default_rng(seed)

    def __enter__(self):
        return self

    def __exit__(self, *args):
        self.close()
        return False


_Env = _gym.Env if _gym is not None else _EnvBase


def _seed_arg(seed):
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ValueError("seed: expected None or an integer >= 0, got %r" % (seed,))
    return int(seed)


class SwimEnv(_Env):
    """A swimming robot and a task, with Gymnasium's API (docs/envs.md).

    SwimEnv(task="cruise", action="gait", model=None, dt=5e-4, frame_skip=40,
    episode_steps=None, normalize=True, reward_weights=None, reset_noise=0.01,
    render_mode=None, render_size=(480, 480), **task_options)

    task: "cruise", "goto", "path" (a planar model, default AmphiBot III) or "depth" (a 3-D
    model, default models/eel3d.json). action: "gait" (freq Hz, amp_deg, waves, turn, and a 3-D
    model's pitch_offset_deg: the law (21), phase-continuous), "setpoints" (rad, each motor) or
    "torque" (N m, each motor). dt: the integrator's step (RK4, s); frame_skip: integrator steps
    per step of the environment (the control period control_dt = frame_skip dt, 20 ms by
    default); episode_steps: steps of the environment before truncation (default: cruise 10 s,
    goto 20 s, path 30 s, depth 20 s). normalize: the action space is [-1, 1] in every entry,
    mapped affinely onto the physical bounds (False: the space is in physical units). Actions
    outside the space are clipped (info["action_clipped"]); NaN or infinite entries and a wrong
    shape are ValueErrors, a non-numeric dtype a TypeError. reward_weights: a dict over the
    task's reward terms (docs/envs.md, Rewards). reset_noise: joint angles (rad) and rates
    (rad/s) start uniform in [-reset_noise, reset_noise].

    Task options: cruise heading (rad, earth frame; None: uniform in [-pi/2, pi/2] each reset),
    target_speed (None: the faster the better); goto target (x, y) m (None: target_distance
    (1.5, 3) m and target_bearing_deg (-90, 90) uniform), tolerance (0.2 m); path path (m, 2)
    points (None: path_segments 4 of path_segment_length 1 m turning by up to path_turn_deg 45),
    lookahead (0.5 m), max_cross_track (1 m), tolerance; depth depth (m below the start; None:
    uniform in depth_range (0.3, 1.0) m). Action bounds: gait_bounds {name: (lo, hi)},
    setpoint_limit (rad, 0.7), torque_limit (N m, the model's servo limit). reset(options=...)
    takes heading, target, path or depth for that episode.

    A diverged simulation ends the episode (terminated, info["diverged"], info["reason"]); step
    after the end of an episode, before reset, or after close is a RuntimeError.
    """

    # the class's (gymnasium.make reads the render modes here); each environment's has its own
    # render_fps, 1 / control_dt
    metadata = {"render_modes": ["rgb_array"], "render_fps": 50.0}

    def __init__(self, task="cruise", action="gait", model=None, dt=5e-4, frame_skip=40,
                 episode_steps=None, normalize=True, reward_weights=None, reset_noise=0.01,
                 render_mode=None, render_size=(480, 480), **task_options):
        if render_mode not in (None, "rgb_array"):
            raise ValueError("render_mode: %r is not None or 'rgb_array'" % (render_mode,))
        self._size = _render_size(render_size)
        self._core = _Core(1, task, action, model, dt, frame_skip, episode_steps, normalize,
                           reward_weights, reset_noise, **task_options)
        c = self._core
        self.render_mode = render_mode
        self.metadata = {"render_modes": ["rgb_array"], "render_fps": 1.0 / c.control_dt}
        self.observation_space = _space(c.obs_low, c.obs_high, np.float64)
        self.action_space = _space(c.act_low, c.act_high, np.float32)
        self._closed = False
        self._started = False

    task = property(lambda s: s._core.task, doc="the task: cruise, goto, path or depth")
    action_mode = property(lambda s: s._core.action, doc="the action mode: gait, setpoints or "
                           "torque")
    model = property(lambda s: s._core.model, doc="the robot's Model")
    sim_dt = property(lambda s: s._core.dt, doc="the integrator's step, s")
    frame_skip = property(lambda s: s._core.frame_skip, doc="integrator steps per env step")
    control_dt = property(lambda s: s._core.control_dt, doc="the control period "
                          "frame_skip * sim_dt, s")
    episode_steps = property(lambda s: s._core.episode_steps, doc="env steps before truncation")
    reward_weights = property(lambda s: dict(s._core.weights), doc="the reward terms' weights")
    observation_names = property(lambda s: s._core.obs_names, doc="the name (with its unit) "
                                 "of each entry of an observation")
    action_names = property(lambda s: s._core.action_names, doc="the name of each entry of an "
                            "action")
    action_units = property(lambda s: s._core.action_units, doc="the physical unit of each "
                            "entry of an action")
    action_bounds = property(lambda s: (s._core.phys_low.copy(), s._core.phys_high.copy()),
                             doc="(low, high): the physical bounds the action space maps onto")
    simulation = property(lambda s: s._core.robots.simulation(0), doc="a lighthill.Simulation "
                          "on the data of the robot the environment steps, for reading (it "
                          "follows the steps; what it writes the environment does not see)")

    def reset(self, *, seed=None, options=None):
        """Start an episode: (obs, info). seed (an integer >= 0) seeds np_random, which draws
        the start's joint noise and the task's random target; options (a dict) sets this
        episode's heading, target, path or depth."""
        if self._closed:
            raise RuntimeError("reset: the environment is closed")
        super().reset(seed=_seed_arg(seed))
        c = self._core
        c.reset([0], [self.np_random], options)
        self._started = True
        return c.observation()[0].copy(), _row(c.state_info(), 0)

    def step(self, action):
        """One step of the environment: (obs, reward, terminated, truncated, info)."""
        if self._closed:
            raise RuntimeError("step: the environment is closed")
        if not self._started:
            raise RuntimeError("step: call reset() before the first step")
        c = self._core
        if c.done[0]:
            raise RuntimeError("step: the episode is over (terminated or truncated); call "
                               "reset()")
        a = c.check_actions(action, (c.nact,))[None, :]
        obs, rew, term, trunc, info, state = c.step(a, np.ones(1, dtype=bool))
        info.update(state)
        return obs[0], float(rew[0]), bool(term[0]), bool(trunc[0]), _row(info, 0)

    def render(self):
        """An RGB frame of the robot from above (numpy uint8, (H, W, 3), render_size), with the
        head's trail and the task (target, path, heading); a 3-D model also from the side."""
        if self._closed:
            raise RuntimeError("render: the environment is closed")
        return self._core.render(0, self._size)

    def close(self):
        """Release the simulation; step, reset and render then raise RuntimeError. Closing twice
        is allowed."""
        self._closed = True

    def __repr__(self):
        return "<lighthill.envs.SwimEnv task=%s action=%s model=%s>" % (
            self._core.task, self._core.action, self._core.model.name)


def _render_size(size):
    try:
        w, h = (int(v) for v in size)
    except (TypeError, ValueError):
        raise TypeError("render_size: expected (width, height) in pixels, got %r"
                        % (size,)) from None
    if not (16 <= w <= 4096 and 16 <= h <= 4096):
        raise ValueError("render_size: %r is not within 16..4096 pixels" % (size,))
    return w, h


def _row(info, i):
    """Robot i's entries of a dict of arrays: Python floats, bools, strings and numpy arrays."""
    out = {}
    for k, v in info.items():
        if isinstance(v, dict):
            out[k] = _row(v, i)
        elif v.ndim > 1:
            out[k] = v[i].copy()
        elif v.dtype == bool:
            out[k] = bool(v[i])
        elif v.dtype == object:
            out[k] = v[i]
        else:
            out[k] = float(v[i])
    return out


# ---- the vector environment -------------------------------------------------------------------

if _gym is not None:
    _VecBase = _gym.vector.VectorEnv
    _NEXT_STEP = getattr(getattr(_gym.vector, "AutoresetMode", None), "NEXT_STEP", "next_step")
else:
    _VecBase = _EnvBase
    _NEXT_STEP = "next_step"


class VectorSwimEnv(_VecBase):
    """num_envs robots and one task in lockstep, in the shape of Gymnasium's vector
    environments (docs/envs.md, Vector environment): batched observations (num_envs, d),
    rewards, terminated and truncated (num_envs,) arrays, infos a dict of arrays with a boolean
    mask "_key" beside each key.

    VectorSwimEnv(num_envs, task="cruise", action="gait", ...): the arguments of SwimEnv.
    Autoreset: Gymnasium's default, next step: when robot i terminates or truncates, the step
    returns its last observation; the next step() resets it (with its own generator, not
    reseeded) and returns the first observation of its new episode with reward 0, terminated
    and truncated False, and ignores its action. reset(seed=s) seeds robot i with s + i (a list
    seeds each); robot i's episode is then bitwise that of SwimEnv reset with seed s + i.
    reset(options={"reset_mask": mask, ...}) resets only the robots of mask.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50.0, "autoreset_mode": _NEXT_STEP}

    def __init__(self, num_envs, task="cruise", action="gait", model=None, dt=5e-4,
                 frame_skip=40, episode_steps=None, normalize=True, reward_weights=None,
                 reset_noise=0.01, render_mode=None, render_size=(480, 480), **task_options):
        n = _number("num_envs", num_envs, lo=1, hi=10 ** 6, integer=True)
        if render_mode not in (None, "rgb_array"):
            raise ValueError("render_mode: %r is not None or 'rgb_array'" % (render_mode,))
        self._size = _render_size(render_size)
        self._core = _Core(n, task, action, model, dt, frame_skip, episode_steps, normalize,
                           reward_weights, reset_noise, **task_options)
        c = self._core
        self.num_envs = n
        self.render_mode = render_mode
        self.metadata = {"render_modes": ["rgb_array"], "render_fps": 1.0 / c.control_dt,
                         "autoreset_mode": _NEXT_STEP}
        self.single_observation_space = _space(c.obs_low, c.obs_high, np.float64)
        self.single_action_space = _space(c.act_low, c.act_high, np.float32)
        self.observation_space = _space(np.tile(c.obs_low, (n, 1)), np.tile(c.obs_high, (n, 1)),
                                        np.float64)
        self.action_space = _space(np.tile(c.act_low, (n, 1)), np.tile(c.act_high, (n, 1)),
                                   np.float32)
        self._rngs = [np.random.default_rng() for _ in range(n)]
        self._autoreset = np.zeros(n, dtype=bool)
        self.closed = False  # Gymnasium's VectorEnv attribute: True after close()
        self._started = False

    task = SwimEnv.task
    action_mode = SwimEnv.action_mode
    model = SwimEnv.model
    sim_dt = SwimEnv.sim_dt
    frame_skip = SwimEnv.frame_skip
    control_dt = SwimEnv.control_dt
    episode_steps = SwimEnv.episode_steps
    reward_weights = SwimEnv.reward_weights
    observation_names = SwimEnv.observation_names
    action_names = SwimEnv.action_names
    action_units = SwimEnv.action_units
    action_bounds = SwimEnv.action_bounds

    def reset(self, *, seed=None, options=None):
        """Reset every robot (or those of options["reset_mask"]): (obs (num_envs, d), infos).
        seed: None, an integer (robot i gets seed + i) or a list of num_envs seeds."""
        if self.closed:
            raise RuntimeError("reset: the environment is closed")
        n = self.num_envs
        if isinstance(seed, (list, tuple)):
            if len(seed) != n:
                raise ValueError("seed: expected %d seeds, got %d" % (n, len(seed)))
            seeds = [_seed_arg(s) for s in seed]
            base = None
        else:
            base = _seed_arg(seed)
            seeds = [None if base is None else base + i for i in range(n)]
        if base is not None:
            self._np_random = np.random.default_rng(base)
        for i, s in enumerate(seeds):
            if s is not None:
                self._rngs[i] = np.random.default_rng(s)
        mask = np.ones(n, dtype=bool)
        opts = dict(options) if options is not None else None
        if opts is not None and "reset_mask" in opts:
            m = np.asarray(opts.pop("reset_mask"))
            if m.shape != (n,) or m.dtype != bool:
                raise ValueError("options['reset_mask']: expected a bool array of shape (%d,)"
                                 % n)
            if not self._started and not m.all():
                raise RuntimeError("reset: the first reset resets every robot")
            mask = m.copy()
        c = self._core
        c.reset(np.flatnonzero(mask), self._rngs, opts)
        self._autoreset[mask] = False
        self._started = True
        return c.observation(), _vinfo(c.state_info(), mask)

    def step(self, actions):
        """One step of every robot: (obs, rewards, terminated, truncated, infos), arrays over
        the robots; robots whose episode ended the step before are reset instead (autoreset,
        next step)."""
        if self.closed:
            raise RuntimeError("step: the environment is closed")
        if not self._started:
            raise RuntimeError("step: call reset() before the first step")
        c = self._core
        a = c.check_actions(actions, (self.num_envs, c.nact))
        auto = self._autoreset.copy()
        if auto.any():
            c.reset(np.flatnonzero(auto), self._rngs, None)
        active = ~auto
        obs, rew, term, trunc, info, state = c.step(a, active)
        self._autoreset = term | trunc
        infos = _vinfo(info, active)
        infos.update(_vinfo(state, np.ones(self.num_envs, dtype=bool)))
        return obs, rew, term, trunc, infos

    def render(self):
        """A tuple of RGB frames (uint8 (H, W, 3)), one per robot."""
        if self.closed:
            raise RuntimeError("render: the environment is closed")
        return tuple(self._core.render(i, self._size) for i in range(self.num_envs))

    def close(self, **kwargs):
        """Release the robots; step, reset and render then raise RuntimeError (twice is
        allowed)."""
        self.closed = True

    def close_extras(self, **kwargs):
        """Nothing beyond close() (Gymnasium's hook)."""

    def __repr__(self):
        return "<lighthill.envs.VectorSwimEnv num_envs=%d task=%s action=%s>" % (
            self.num_envs, self._core.task, self._core.action)


def _vinfo(info, mask):
    """A dict of arrays as Gymnasium's vector infos: each key's array and "_key", the robots
    that report it."""
    out = {}
    for k, v in info.items():
        if isinstance(v, dict):
            out[k] = _vinfo(v, mask)
            out["_" + k] = mask.copy()
        else:
            out[k] = np.where(mask.reshape((-1,) + (1,) * (v.ndim - 1)), v,
                              np.zeros((), dtype=v.dtype) if v.dtype != object else "")
            out["_" + k] = mask.copy()
    return out


def _id_kwargs(env_id, kwargs):
    if env_id not in ENV_IDS:
        raise ValueError("env_id: %r is not one of %s" % (env_id, ", ".join(ENV_IDS)))
    return dict(ENV_IDS[env_id], **kwargs)


def make(env_id, **kwargs):
    """The SwimEnv of a registered id (ENV_IDS), more arguments added, without Gymnasium:
    make("lighthill/AmphiBotGoto-v0", action="torque") is SwimEnv("goto", action="torque")."""
    return SwimEnv(**_id_kwargs(env_id, kwargs))


def make_vec(env_id, num_envs, **kwargs):
    """The VectorSwimEnv of num_envs robots of a registered id (ENV_IDS), without Gymnasium."""
    return VectorSwimEnv(num_envs, **_id_kwargs(env_id, kwargs))


# ---- Gymnasium's registry ---------------------------------------------------------------------


def _register():
    if _gym is None:
        return
    import inspect
    has_vec = "vector_entry_point" in inspect.signature(_gym.register).parameters
    for env_id, kw in ENV_IDS.items():
        if env_id in _gym.registry:
            continue
        extra = {"vector_entry_point": "lighthill.envs:VectorSwimEnv"} if has_vec else {}
        _gym.register(id=env_id, entry_point="lighthill.envs:SwimEnv", kwargs=dict(kw),
                      nondeterministic=False, **extra)


_register()
