# SPDX-License-Identifier: MIT
"""The tasks of lighthill.envs (docs/envs.md): the tasks, action modes and their defaults, the
checks of the environments' arguments, and _Core, one task on n robots (actions in; observations,
reward terms, terminations and infos out; rendering). Package-private: lighthill.envs builds
SwimEnv and VectorSwimEnv on _Core and re-exports TASKS and ACTIONS."""
import math
import numbers
import os

import numpy as np

from ._api import Gait, LighthillError, Model, _run_check
from ._envs_robots import _Robots

TASKS = ("cruise", "goto", "path", "depth")
ACTIONS = ("gait", "setpoints", "torque")

# default episode length of each task, in simulated seconds (episode_steps = this / control_dt)
_EPISODE_S = {"cruise": 10.0, "goto": 20.0, "path": 30.0, "depth": 20.0}
# default reward weights of each task (docs/envs.md, Rewards)
_WEIGHTS = {
    "cruise": {"speed": 1.0, "lateral": 0.0, "power": 0.01, "diverged": 0.0},
    "goto": {"progress": 1.0, "reach": 10.0, "power": 0.01, "diverged": 0.0},
    "path": {"progress": 1.0, "cross_track": 1.0, "finish": 10.0, "off_path": 10.0,
             "power": 0.01, "diverged": 0.0},
    "depth": {"depth": 1.0, "power": 0.01, "diverged": 0.0},
}
# gait actions: (name, unit, default bounds); a 3-D model adds the pitch offset
_GAIT_PARAMS = (("freq", "Hz", (0.3, 2.0)), ("amp_deg", "deg", (0.0, 40.0)),
                ("waves", "1", (0.25, 1.5)), ("turn", "1", (-0.5, 0.5)))
_PITCH_PARAM = ("pitch_offset_deg", "deg", (-3.0, 3.0))


def _wrap(a):
    """Angles into [-pi, pi)."""
    return (a + np.pi) % (2 * np.pi) - np.pi


# ---- the core: n robots and one task, vectorised ---------------------------------------------


def _default_model(task):
    if task != "depth":
        return Model.amphibot3()
    here = os.path.dirname(os.path.abspath(__file__))
    from . import _lib
    cands = [os.path.join(here, "..", "..", "models", "eel3d.json"),  # the source tree
             os.path.join(os.path.dirname(_lib.LIBRARY_PATH or ""), "..", "share", "lighthill",
                          "models", "eel3d.json")]  # cmake --install's share/lighthill/models
    for c in cands:
        if os.path.isfile(c):
            return Model.load(os.path.normpath(c))
    raise FileNotFoundError("task 'depth': models/eel3d.json not found (looked in %s); pass "
                            "model=lighthill.Model.load(PATH) of a 3-D model"
                            % ", ".join(os.path.normpath(c) for c in cands))


def _number(name, x, lo=None, hi=None, integer=False):
    if isinstance(x, bool) or not isinstance(x, numbers.Real) or (
            integer and not isinstance(x, numbers.Integral)):
        raise TypeError("%s: expected %s, got %r" % (name, "an integer" if integer else
                                                     "a number", x))
    v = int(x) if integer else float(x)
    if not math.isfinite(v) or (lo is not None and v < lo) or (hi is not None and v > hi):
        raise ValueError("%s: %r is not %s" % (name, x, "within [%s, %s]" % (lo, hi)
                                                if hi is not None else ">= %s" % lo
                                                if lo is not None else "finite"))
    return v


def _pair(name, x):
    try:
        a = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError("%s: expected (low, high), got %r" % (name, x)) from None
    if a.shape != (2,) or not np.all(np.isfinite(a)) or a[0] > a[1]:
        raise ValueError("%s: expected finite (low, high) with low <= high, got %r" % (name, x))
    return float(a[0]), float(a[1])


def _point(name, x, dim=2):
    try:
        a = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError("%s: expected %d numbers, got %r" % (name, dim, x)) from None
    if a.shape != (dim,) or not np.all(np.isfinite(a)):
        raise ValueError("%s: expected %d finite numbers, got %r" % (name, dim, x))
    return a


def _polyline(name, x):
    try:
        a = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError("%s: expected an array of points (m, 2), got %r" % (name, x)) from None
    if a.ndim != 2 or a.shape[1] != 2 or a.shape[0] < 2 or not np.all(np.isfinite(a)):
        raise ValueError("%s: expected at least 2 finite points, shape (m, 2), got shape %s"
                         % (name, a.shape))
    if not np.sum(np.hypot(*np.diff(a, axis=0).T)) > 0:
        raise ValueError("%s: the path has length 0" % name)
    return a


class _Core:
    """One task on n robots: actions in, observations, rewards, terminations and infos out, as
    arrays over the robots (SwimEnv is n = 1, VectorSwimEnv any n)."""

    def __init__(self, n, task="cruise", action="gait", model=None, dt=5e-4, frame_skip=40,
                 episode_steps=None, normalize=True, reward_weights=None, reset_noise=0.01,
                 heading=None, target_speed=None, target=None, target_distance=(1.5, 3.0),
                 target_bearing_deg=(-90.0, 90.0), tolerance=0.2, path=None, path_segments=4,
                 path_segment_length=1.0, path_turn_deg=45.0, lookahead=0.5, max_cross_track=1.0,
                 depth=None, depth_range=(0.3, 1.0), gait_bounds=None, setpoint_limit=0.7,
                 torque_limit=None):
        if not isinstance(task, str) or task not in TASKS:
            raise ValueError("task: %r is not one of %s" % (task, ", ".join(TASKS)))
        if not isinstance(action, str) or action not in ACTIONS:
            raise ValueError("action: %r is not one of %s" % (action, ", ".join(ACTIONS)))
        if model is None:
            model = _default_model(task)
        if not isinstance(model, Model):
            raise TypeError("model: expected a lighthill.Model, got %s" % type(model).__name__)
        if task == "depth" and not model.is_3d:
            raise ValueError("task 'depth': model %r is planar; it needs a 3-D model "
                             "(models/eel3d.json, docs/3d.md)" % model.name)
        if task != "depth" and model.is_3d:
            raise ValueError("task %r: model %r is 3-D; the planar tasks take a planar model"
                             % (task, model.name))
        self.n, self.task, self.action, self.model = n, task, action, model
        self.is3d = bool(model.is_3d)
        self.dt = _number("dt", dt, lo=0.0)
        if not self.dt > 0:
            raise ValueError("dt: %r is not > 0" % (dt,))
        self.frame_skip = _number("frame_skip", frame_skip, lo=1, hi=10 ** 7, integer=True)
        self.control_dt = self.frame_skip * self.dt
        if episode_steps is None:
            episode_steps = max(1, int(round(_EPISODE_S[task] / self.control_dt)))
        self.episode_steps = _number("episode_steps", episode_steps, lo=1, hi=10 ** 9,
                                     integer=True)
        if not isinstance(normalize, (bool, np.bool_)):
            raise TypeError("normalize: expected True or False, got %r" % (normalize,))
        self.normalize = bool(normalize)
        self.reset_noise = _number("reset_noise", reset_noise, lo=0.0, hi=1.0)
        w = dict(_WEIGHTS[task])
        if reward_weights is not None:
            if not isinstance(reward_weights, dict):
                raise TypeError("reward_weights: expected a dict, got %s"
                                % type(reward_weights).__name__)
            for k, v in reward_weights.items():
                if k not in w:
                    raise ValueError("reward_weights: %r is not a term of task %r (its terms: "
                                     "%s)" % (k, task, ", ".join(w)))
                w[k] = _number("reward_weights[%r]" % k, v)
        self.weights = w
        # the task's settings
        self.heading = None if heading is None else _number("heading", heading)
        self.target_speed = None if target_speed is None else _number("target_speed",
                                                                      target_speed)
        self.target = None if target is None else _point("target", target)
        self.target_distance = _pair("target_distance", target_distance)
        if self.target_distance[0] <= 0:
            raise ValueError("target_distance: the low bound must be > 0")
        self.target_bearing = tuple(np.radians(_pair("target_bearing_deg",
                                                     target_bearing_deg)))
        self.tolerance = _number("tolerance", tolerance, lo=0.0)
        self.path = None if path is None else _polyline("path", path)
        self.path_segments = _number("path_segments", path_segments, lo=1, hi=1000,
                                     integer=True)
        self.path_segment_length = _number("path_segment_length", path_segment_length,
                                           lo=1e-3)
        self.path_turn = math.radians(_number("path_turn_deg", path_turn_deg, lo=0.0,
                                              hi=180.0))
        self.lookahead = _number("lookahead", lookahead, lo=0.0)
        self.max_cross_track = _number("max_cross_track", max_cross_track, lo=0.0)
        self.depth = None if depth is None else _number("depth", depth)
        self.depth_range = _pair("depth_range", depth_range)
        # the actions: physical bounds, names, units
        self._gait_base = Gait(freq=1.0, amp_deg=0.0, waves=0.5, turn=0.0, ramp=0.0)
        if action == "gait":
            params = _GAIT_PARAMS + ((_PITCH_PARAM,) if self.is3d else ())
            bounds = {p[0]: p[2] for p in params}
            if gait_bounds is not None:
                if not isinstance(gait_bounds, dict):
                    raise TypeError("gait_bounds: expected a dict, got %s"
                                    % type(gait_bounds).__name__)
                for k, v in gait_bounds.items():
                    if k not in bounds:
                        raise ValueError("gait_bounds: %r is not one of %s"
                                         % (k, ", ".join(bounds)))
                    bounds[k] = _pair("gait_bounds[%r]" % k, v)
            self._check_gait_bounds(bounds)
            self.action_names = tuple(p[0] for p in params)
            self.action_units = tuple(p[1] for p in params)
            lo = np.array([bounds[k][0] for k in self.action_names])
            hi = np.array([bounds[k][1] for k in self.action_names])
        else:
            M = model.nmotor
            if action == "setpoints":
                lim = _number("setpoint_limit", setpoint_limit, lo=0.0)
                unit = "rad"
            else:
                lim = model.torque_limit if torque_limit is None else torque_limit
                lim = _number("torque_limit", lim if lim > 0 else 1.0, lo=0.0)
                unit = "N m"
            if not lim > 0:
                raise ValueError("%s: must be > 0" % ("setpoint_limit" if action == "setpoints"
                                                      else "torque_limit"))
            self.action_names = tuple("motor%d" % (i + 1) for i in range(M))
            self.action_units = (unit,) * M
            lo, hi = np.full(M, -lim), np.full(M, lim)
        self.phys_low, self.phys_high = lo.astype(np.float64), hi.astype(np.float64)
        self.nact = len(self.action_names)
        if self.normalize:
            self.act_low, self.act_high = -np.ones(self.nact), np.ones(self.nact)
        else:
            self.act_low, self.act_high = self.phys_low.copy(), self.phys_high.copy()
        # the space's bounds as the space holds them (float32), for clipping
        self.act_low = self.act_low.astype(np.float32).astype(np.float64)
        self.act_high = self.act_high.astype(np.float32).astype(np.float64)
        try:  # dt against the model's stiffest joint (every mode; gait: also the fastest wave)
            _run_check(model, self._gait_base._c(), self.dt)
        except LighthillError as e:
            raise ValueError(str(e) if str(e).startswith("dt") else "dt: %s" % e) from None
        ctl = {"gait": "gait", "setpoints": "setpoint", "torque": "torque"}[action]
        self.robots = _Robots(model, n, ctl, self._gait_base)
        self._make_obs_names()
        self._alloc()

    def _check_gait_bounds(self, bounds):
        """Every corner of the gait bounds is a gait lh_gait_check accepts and the highest
        frequency one lh_run_check accepts with dt, so the fields can be written each step
        without checking again."""
        base = dict(freq=1.0, amp_deg=10.0, waves=0.5, turn=0.0, ramp=0.0)
        for k, (lo, hi) in bounds.items():
            for v in (lo, hi):
                try:
                    Gait(**dict(base, **{k: v}))
                except LighthillError as e:
                    raise ValueError("gait_bounds: %s = %g is refused: %s" % (k, v, e)) from None
        if not bounds["freq"][0] > 0:
            raise ValueError("gait_bounds: freq must be > 0")
        g = Gait(**dict(base, freq=bounds["freq"][1]))
        try:
            _run_check(self.model, g._c(), self.dt)
        except LighthillError as e:
            raise ValueError("gait_bounds / dt: %s" % e) from None

    def _make_obs_names(self):
        nj = self.model.njnt
        if self.is3d:
            names = ["v_x_mps", "v_y_mps", "v_z_mps", "w_x_radps", "w_y_radps", "w_z_radps"]
        else:
            names = ["v_x_mps", "v_y_mps", "w_z_radps"]
        names += ["r%d_rad" % (j + 1) for j in range(nj)]
        names += ["rdot%d_radps" % (j + 1) for j in range(nj)]
        names += {
            "cruise": ["heading_error_sin", "heading_error_cos", "speed_along_mps",
                       "speed_across_mps"],
            "goto": ["target_forward_m", "target_left_m", "target_distance_m"],
            "path": ["cross_track_m", "path_angle_sin", "path_angle_cos", "lookahead_forward_m",
                     "lookahead_left_m", "path_remaining_m"],
            "depth": ["depth_m", "depth_error_m", "depth_rate_mps", "pitch_rad", "roll_rad",
                      "heading_sin", "heading_cos"],
        }[self.task]
        if self.action == "gait":
            names += ["phase_sin", "phase_cos"]
        names += ["last_" + a for a in self.action_names]
        self.obs_names = tuple(names)
        lo = np.full(len(names), -np.inf)
        hi = np.full(len(names), np.inf)
        for i, k in enumerate(names):
            if k.endswith("_sin") or k.endswith("_cos") or k.startswith("last_"):
                lo[i], hi[i] = -1.0, 1.0
            elif k in ("target_distance_m", "path_remaining_m"):
                lo[i] = 0.0
        self.obs_low, self.obs_high = lo, hi

    def _alloc(self):
        n = self.n
        self._all = np.arange(n)
        self.steps = np.zeros(n, dtype=np.int64)
        self.done = np.ones(n, dtype=bool)  # needs a reset
        self.t = np.zeros(n)  # elapsed simulated time of the episode, s
        self.phase = np.zeros(n)  # the gait's phase, cycles in [0, 1)
        self.freq = np.ones(n)
        self.last_norm = np.zeros((n, self.nact))
        self.p_prev = np.zeros((n, 3))
        self.heading_target = np.zeros(n)
        self.targets = np.zeros((n, 2))
        self.dist_prev = np.zeros(n)
        self.depth_target = np.zeros(n)
        self.s_prev = np.zeros(n)
        m = (self.path.shape[0] if self.path is not None else self.path_segments + 1)
        self.paths = np.zeros((n, m, 2))
        self._geom = None
        self.trails = [[] for _ in range(n)]
        self._read()

    # -- state ----------------------------------------------------------------------------------

    def _read(self):
        """Read the robots' state into the arrays the task uses."""
        pose, twist, r, rdot = self.robots.state()
        self.twist, self.r, self.rdot = twist, r, rdot
        if self.is3d:
            w, x, y, z = pose[:, 3], pose[:, 4], pose[:, 5], pose[:, 6]
            self.yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
            self.pitch = np.arcsin(np.minimum(np.maximum(2 * (w * y - z * x), -1.0), 1.0))
            self.roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
            self.pos = pose[:, :3].copy()
            # earth-frame head velocity: R(q) V
            V = twist[:, :3]
            R = np.empty((self.n, 3, 3))
            R[:, 0, 0] = 1 - 2 * (y * y + z * z)
            R[:, 0, 1] = 2 * (x * y - w * z)
            R[:, 0, 2] = 2 * (x * z + w * y)
            R[:, 1, 0] = 2 * (x * y + w * z)
            R[:, 1, 1] = 1 - 2 * (x * x + z * z)
            R[:, 1, 2] = 2 * (y * z - w * x)
            R[:, 2, 0] = 2 * (x * z - w * y)
            R[:, 2, 1] = 2 * (y * z + w * x)
            R[:, 2, 2] = 1 - 2 * (x * x + y * y)
            self.vel = np.einsum("nij,nj->ni", R, V)
        else:
            self.yaw = pose[:, 2].copy()
            self.pitch = self.roll = np.zeros(self.n)
            self.pos = np.zeros((self.n, 3))
            self.pos[:, :2] = pose[:, :2]
            c, s = np.cos(self.yaw), np.sin(self.yaw)
            self.vel = np.zeros((self.n, 3))
            self.vel[:, 0] = c * twist[:, 0] - s * twist[:, 1]
            self.vel[:, 1] = s * twist[:, 0] + c * twist[:, 1]
        # the swimming direction: the head frame's x axis points to the tail (docs/conventions.md)
        self.head = _wrap(self.yaw + np.pi)
        self._proj = None  # the path projection of this state (path_state)

    # -- reset ----------------------------------------------------------------------------------

    def reset(self, idx, rngs, options):
        """Reset the robots idx (their generators rngs[i]) with the reset options (dict or
        None)."""
        opts = {} if options is None else options
        if not isinstance(opts, dict):
            raise TypeError("options: expected a dict or None, got %s" % type(opts).__name__)
        known = {"cruise": ("heading",), "goto": ("target",), "path": ("path",),
                 "depth": ("depth",)}[self.task]
        for k in opts:
            if k not in known:
                raise ValueError("options: %r is not a reset option of task %r (its options: "
                                 "%s)" % (k, self.task, ", ".join(known)))
        o_heading = None if opts.get("heading") is None else _number("options['heading']",
                                                                      opts["heading"])
        o_target = None if opts.get("target") is None else _point("options['target']",
                                                                   opts["target"])
        o_path = None if opts.get("path") is None else _polyline("options['path']", opts["path"])
        o_depth = None if opts.get("depth") is None else _number("options['depth']",
                                                                  opts["depth"])
        if o_path is not None and o_path.shape[0] != self.paths.shape[1]:
            self._grow_paths(o_path.shape[0])
        nj = self.model.njnt
        for i in idx:
            rng = rngs[i]
            noise = self.reset_noise
            r = rng.uniform(-noise, noise, nj) if noise > 0 else np.zeros(nj)
            rdot = rng.uniform(-noise, noise, nj) if noise > 0 else np.zeros(nj)
            # the head at the origin, swimming along +x (yaw pi: the head frame's x axis points
            # to the tail)
            pose = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0] if self.is3d else [0.0, 0.0, math.pi]
            self.robots.reset(i, pose, r, rdot)
            if self.task == "cruise":
                h = o_heading if o_heading is not None else self.heading
                self.heading_target[i] = float(_wrap(h)) if h is not None else \
                    rng.uniform(-np.pi / 2, np.pi / 2)
            elif self.task == "goto":
                t = o_target if o_target is not None else self.target
                if t is None:
                    d = rng.uniform(*self.target_distance)
                    b = rng.uniform(*self.target_bearing)
                    t = np.array([d * math.cos(b), d * math.sin(b)])
                self.targets[i] = t
            elif self.task == "path":
                p = o_path if o_path is not None else self.path
                if p is None:
                    p = self._random_path(rng)
                self._set_path(i, p)
            else:
                dd = o_depth if o_depth is not None else self.depth
                self.depth_target[i] = dd if dd is not None else rng.uniform(*self.depth_range)
            self.steps[i] = 0
            self.done[i] = False
            self.t[i] = 0.0
            self.phase[i] = 0.0
            self.freq[i] = 1.0
            self.last_norm[i] = 0.0
            self.trails[i] = [(0.0, 0.0, 0.0)]
        self._read()
        idx = np.asarray(idx, dtype=np.int64)
        self.p_prev[idx] = self.pos[idx]
        if self.task == "goto":
            self.dist_prev[idx] = np.hypot(*(self.targets[idx] - self.pos[idx, :2]).T)
        elif self.task == "path":
            self.s_prev[idx] = 0.0
            s, _, _, _ = self._project(self.pos[:, :2], self.s_prev, window=False)
            self.s_prev[idx] = s[idx]
            self._proj = None

    def _random_path(self, rng):
        """A polyline from the head along +x: path_segments segments of path_segment_length,
        each turned from the last by an angle uniform in [-path_turn, path_turn]."""
        pts = [np.zeros(2)]
        a = 0.0
        for k in range(self.path_segments):
            if k > 0:
                a += rng.uniform(-self.path_turn, self.path_turn)
            pts.append(pts[-1] + self.path_segment_length * np.array([math.cos(a), math.sin(a)]))
        return np.array(pts)

    def _grow_paths(self, m):
        """Room for paths of m vertices (shorter ones are padded with their last vertex, a
        segment of length 0 that no projection picks)."""
        old = self.paths
        mm = max(m, old.shape[1])
        new = np.repeat(old[:, -1:, :], mm, axis=1)
        new[:, :old.shape[1]] = old
        self.paths = new
        self._geom = None

    def _set_path(self, i, p):
        if p.shape[0] > self.paths.shape[1]:
            self._grow_paths(p.shape[0])
        self.paths[i] = p[-1]
        self.paths[i, :p.shape[0]] = p
        self._geom = None

    def _path_geometry(self):
        """Each robot's path as segments: start points, vectors, lengths, the arc length at
        each vertex; computed again only when a path changes."""
        if self._geom is None:
            A, B = self.paths[:, :-1], self.paths[:, 1:]
            seg = B - A
            ln = np.hypot(seg[..., 0], seg[..., 1])
            cum = np.concatenate([np.zeros((self.n, 1)), np.cumsum(ln, axis=1)], axis=1)
            self._geom = (A, seg, ln, cum, np.where(ln > 0, ln, 1.0))
        return self._geom

    def _project(self, p, s_prev, window=True):
        """The head's projection on each robot's path, within the arc-length window
        [s_prev - 0.5 m, s_prev + 1 m] (a crossing further along is not a shortcut): arc length
        s (m), signed cross-track distance (m, > 0: the path is on the robot's right, the head
        left of it), the path's direction there (rad), the path's length (m)."""
        A, seg, ln, cum, safe = self._path_geometry()
        rel = p[:, None, :] - A
        t = (rel[..., 0] * seg[..., 0] + rel[..., 1] * seg[..., 1]) / (safe * safe)
        lo = np.zeros_like(t)
        hi = np.where(ln > 0, 1.0, 0.0)
        if window:
            lo = np.maximum(lo, (s_prev[:, None] - 0.5 - cum[:, :-1]) / safe)
            hi = np.minimum(hi, (s_prev[:, None] + 1.0 - cum[:, :-1]) / safe)
        ok = (lo <= hi) & (ln > 0)
        t = np.minimum(np.maximum(t, lo), np.maximum(lo, hi))
        Q = A + t[..., None] * seg
        d = np.hypot(p[:, None, 0] - Q[..., 0], p[:, None, 1] - Q[..., 1])
        d = np.where(ok, d, np.inf)
        j = np.argmin(d, axis=1)
        rows = np.arange(self.n)
        s = cum[rows, j] + t[rows, j] * ln[rows, j]
        u = seg[rows, j] / safe[rows, j][:, None]
        relj = p - Q[rows, j]
        cross = u[:, 0] * relj[:, 1] - u[:, 1] * relj[:, 0]
        return s, cross, np.arctan2(u[:, 1], u[:, 0]), cum[:, -1]

    def path_state(self):
        """_project of the current state around s_prev, computed once per state."""
        if self._proj is None:
            self._proj = self._project(self.pos[:, :2], self.s_prev)
        return self._proj

    def _path_point(self, s):
        """The point at arc length s (clamped to the path) of each robot's path."""
        A, seg, ln, cum, _ = self._path_geometry()
        s = np.minimum(np.maximum(s, 0.0), cum[:, -1])
        j = np.minimum((cum[:, 1:-1] <= s[:, None]).sum(axis=1), ln.shape[1] - 1)
        rows = np.arange(self.n)
        safe = np.where(ln[rows, j] > 0, ln[rows, j], 1.0)
        t = np.minimum(np.maximum((s - cum[rows, j]) / safe, 0.0), 1.0)
        return A[rows, j] + t[:, None] * seg[rows, j]

    # -- actions --------------------------------------------------------------------------------

    def check_actions(self, a, shape):
        """The actions as float64 of the given shape: TypeError for a non-numeric dtype,
        ValueError for a wrong shape or NaN/inf entries."""
        try:
            x = np.asarray(a)
        except Exception as e:  # noqa: BLE001 (an array-like that cannot be read)
            raise TypeError("action: expected an array of numbers, got %s (%s)"
                            % (type(a).__name__, e)) from None
        if x.dtype.kind not in "iuf":
            raise TypeError("action: expected an array of real numbers, got dtype %s"
                            % x.dtype)
        if x.shape != shape:
            raise ValueError("action: expected shape %s (%s), got shape %s"
                             % (shape, ", ".join(self.action_names), x.shape))
        x = x.astype(np.float64)
        if not np.all(np.isfinite(x)):
            bad = np.argwhere(~np.isfinite(x))
            raise ValueError("action: NaN or infinite entries (first at index %s)"
                             % (tuple(int(v) for v in bad[0]),))
        return x

    def _physical(self, a):
        """Actions in the space's units (clipped) to physical units."""
        if not self.normalize:
            return a
        return self.phys_low + (a + 1.0) * 0.5 * (self.phys_high - self.phys_low)

    def _to_norm(self, phys):
        span = self.phys_high - self.phys_low
        return np.where(span > 0, 2.0 * (phys - self.phys_low) / np.where(span > 0, span, 1.0)
                        - 1.0, 0.0)

    # -- step -----------------------------------------------------------------------------------

    def step(self, a, active):
        """One step of the environment for the robots where active, with actions a (n, nact)
        in the space's units (checked). Returns (obs, rewards, terminated, truncated, step_info,
        state_info), arrays over the robots."""
        lo, hi = self.act_low, self.act_high
        clipped = ((a < lo) | (a > hi)).any(axis=1)
        a = np.minimum(np.maximum(a, lo), hi)
        phys = self._physical(a)
        full = bool(active.all())  # every robot steps (a single environment always)

        def sel(new, old):  # new where active, else old
            return new if full else np.where(active.reshape((-1,) + (1,) * (np.ndim(new) - 1)),
                                             new, old)

        self.last_norm = sel(a if self.normalize else self._to_norm(phys), self.last_norm)
        R = self.robots
        idx = self._all if full else np.flatnonzero(active)
        if self.action == "gait":
            f = phys[:, 0]
            amp = np.radians(phys[:, 1])
            po = np.radians(phys[:, 4]) if self.is3d else np.zeros(self.n)
            R.set_gaits(idx, f[idx], amp[idx], phys[idx, 2], phys[idx, 3], po[idx])
            # the law (21) is a function of nu t: the clock is set so that the phase goes on
            # where it was (a new frequency does not jump the wave)
            R.set_times(idx, self.phase[idx] / f[idx])
            self.freq = sel(f, self.freq)
        else:
            R.set_ctrls(idx, phys[idx])
        t0 = R.time()
        bad = R.step(self.dt, self.frame_skip, idx)
        t1 = R.time()
        elapsed = sel(t1 - t0, 0.0)
        if self.action == "gait":
            ph = self.freq * t1
            self.phase = sel(ph - np.floor(ph), self.phase)
        self.t += elapsed
        self.steps += active
        self._read()
        power = R.power()
        power_ok = np.isfinite(power)
        power = np.where(power_ok, power, 0.0)
        dts = np.where(elapsed > 0, elapsed, self.control_dt)
        dp = self.pos - self.p_prev
        self.p_prev = sel(self.pos, self.p_prev)
        w = self.weights
        terms = {}
        term = np.zeros(self.n, dtype=bool)
        success = np.zeros(self.n, dtype=bool)
        reason = np.full(self.n, "", dtype=object)
        info = {}
        if self.task == "cruise":
            c, s = np.cos(self.heading_target), np.sin(self.heading_target)
            along = (dp[:, 0] * c + dp[:, 1] * s) / dts
            across = (dp[:, 1] * c - dp[:, 0] * s) / dts
            if self.target_speed is None:
                terms["speed"] = w["speed"] * along
            else:
                terms["speed"] = -w["speed"] * np.abs(along - self.target_speed)
            terms["lateral"] = -w["lateral"] * np.abs(across)
            info["speed_along_mps"] = along
        elif self.task == "goto":
            dist = np.hypot(*(self.targets - self.pos[:, :2]).T)
            terms["progress"] = w["progress"] * (self.dist_prev - dist) / dts
            reached = dist < self.tolerance
            terms["reach"] = np.where(reached, w["reach"], 0.0)
            self.dist_prev = sel(dist, self.dist_prev)
            term |= reached
            success |= reached
            reason[reached] = "reached"
        elif self.task == "path":
            s, cross, _, length = self.path_state()
            terms["progress"] = w["progress"] * (s - self.s_prev) / dts
            terms["cross_track"] = -w["cross_track"] * np.abs(cross)
            finished = s >= length - self.tolerance
            off = np.abs(cross) > self.max_cross_track
            off &= ~finished
            terms["finish"] = np.where(finished, w["finish"], 0.0)
            terms["off_path"] = np.where(off, -w["off_path"], 0.0)
            self.s_prev = sel(s, self.s_prev)
            term |= finished | off
            success |= finished
            reason[finished] = "finished"
            reason[off] = "off_path"
        else:
            err = -self.pos[:, 2] - self.depth_target
            terms["depth"] = -w["depth"] * np.abs(err)
            success |= np.abs(err) < 0.05
        terms["power"] = -w["power"] * power
        div = np.zeros(self.n, dtype=bool)
        for i in bad:
            div[i] = True
        obs = self.observation()
        nonfinite = active & ~np.isfinite(obs).all(axis=1)
        div |= nonfinite | (active & ~power_ok)
        terms["diverged"] = np.where(div, -w["diverged"], 0.0)
        for i in (np.flatnonzero(div) if div.any() else ()):
            reason[i] = "diverged: " + (bad.get(int(i)) or "the state or its power is not "
                                        "finite")
            success[i] = False
        term |= div
        for k in terms:
            terms[k] = sel(terms[k], 0.0)
        reward = sum(terms.values())
        trunc = (self.steps >= self.episode_steps) & ~term
        reason[trunc] = "time_limit"
        term &= active
        trunc &= active
        self.done |= term | trunc
        for i in idx:
            tr = self.trails[i]
            if len(tr) < 20000:
                tr.append(tuple(self.pos[i]))
        info.update(reward_terms=terms, action_clipped=clipped, action_applied=a,
                    diverged=div, reason=reason, is_success=success, power_w=power)
        if nonfinite.any():
            obs = np.where(np.isfinite(obs), obs, 0.0)
        return obs, reward, term, trunc, info, self.state_info()

    # -- observations and infos -----------------------------------------------------------------

    def observation(self):
        """The observation of every robot, (n, len(obs_names)) float64 (docs/envs.md)."""
        o = np.empty((self.n, len(self.obs_names)))
        nt, nj = self.twist.shape[1], self.r.shape[1]
        o[:, :nt] = self.twist
        o[:, nt:nt + nj] = self.r
        o[:, nt + nj:nt + 2 * nj] = self.rdot
        k = nt + 2 * nj
        h = self.head
        p = self.pos[:, :2]
        if self.task == "cruise":
            e = _wrap(self.heading_target - h)
            c, s = np.cos(self.heading_target), np.sin(self.heading_target)
            v = self.vel
            cols = (np.sin(e), np.cos(e), v[:, 0] * c + v[:, 1] * s, v[:, 1] * c - v[:, 0] * s)
        elif self.task == "goto":
            rel = self.targets - p
            cols = self._frame(rel, h) + [np.hypot(rel[:, 0], rel[:, 1])]
        elif self.task == "path":
            s, cross, ang, length = self.path_state()
            e = _wrap(ang - h)
            la = self._path_point(s + self.lookahead) - p
            cols = [cross, np.sin(e), np.cos(e)] + self._frame(la, h) + [
                np.maximum(length - s, 0.0)]
        else:
            depth = -self.pos[:, 2]
            cols = (depth, depth - self.depth_target, -self.vel[:, 2], self.pitch, self.roll,
                    np.sin(h), np.cos(h))
        if self.action == "gait":
            cols = tuple(cols) + (np.sin(2 * np.pi * self.phase), np.cos(2 * np.pi * self.phase))
        for col in cols:
            o[:, k] = col
            k += 1
        o[:, k:] = self.last_norm
        return o

    @staticmethod
    def _frame(rel, h):
        """Earth-frame vectors in the swimming frame: (forward, left)."""
        c, s = np.cos(h), np.sin(h)
        return [c * rel[:, 0] + s * rel[:, 1], -s * rel[:, 0] + c * rel[:, 1]]

    def state_info(self):
        """The info keys of reset and step: time, pose, speed and the task's quantities."""
        info = {"t_s": self.t.copy(), "x": self.pos[:, 0].copy(), "y": self.pos[:, 1].copy(),
                "yaw": self.yaw.copy(), "heading": self.head.copy()}
        if self.is3d:
            info.update(z=self.pos[:, 2].copy(), pitch=self.pitch.copy(), roll=self.roll.copy())
        if self.task == "cruise":
            info["heading_target"] = self.heading_target.copy()
        elif self.task == "goto":
            info["target"] = self.targets.copy()
            info["distance_m"] = np.hypot(*(self.targets - self.pos[:, :2]).T)
        elif self.task == "path":
            s, cross, _, length = self.path_state()
            info.update(progress_m=s, cross_track_m=cross, path_length_m=length)
        else:
            info.update(depth_m=-self.pos[:, 2], depth_error_m=-self.pos[:, 2] -
                        self.depth_target, target_depth_m=self.depth_target.copy())
        return info

    # -- rendering ------------------------------------------------------------------------------

    def render(self, i, size):
        """An RGB frame (H, W, 3) uint8 of robot i from above (a 3-D model: from above in the
        upper part, from the side below), drawn with Pillow."""
        try:
            from PIL import Image, ImageDraw
        except ImportError as e:
            raise RuntimeError("render: needs Pillow (Debian: apt-get install python3-pil): %s"
                               % e) from None
        W, H = size
        img = Image.new("RGB", (W, H), (232, 242, 250))
        dr = ImageDraw.Draw(img)
        x, y, z = (np.asarray(v) for v in self.robots.midline3d(i))
        trail = np.array(self.trails[i]) if self.trails[i] else np.zeros((1, 3))
        pts = [np.stack([x, y], axis=1), trail[:, :2]]
        if self.task == "goto":
            pts.append(self.targets[i][None, :])
        elif self.task == "path":
            pts.append(self.paths[i])
        top_h = int(H * 0.62) if self.is3d else H
        L = max(self.model.total_length, 1e-3)
        allp = np.concatenate(pts)
        if self.task in ("cruise", "depth"):  # follow the robot
            c = np.array([x.mean(), y.mean()])
            half = np.array([1.6 * L, 1.6 * L * top_h / W])
        else:  # the whole task in view
            lo, hi = allp.min(axis=0) - 0.3 * L, allp.max(axis=0) + 0.3 * L
            c, half = (lo + hi) / 2, np.maximum((hi - lo) / 2, 1.6 * L * np.array([1, top_h / W]))
        scale = min(W / (2 * half[0]), top_h / (2 * half[1]))

        def tp(px, py):  # earth (m) to pixels of the top view
            return [(W / 2 + (a - c[0]) * scale, top_h / 2 - (b - c[1]) * scale)
                    for a, b in zip(np.atleast_1d(px), np.atleast_1d(py))]

        grid = 0.5 if 2 * half[0] < 20 else 5.0
        for gx in np.arange(math.floor((c[0] - W / 2 / scale) / grid),
                            math.ceil((c[0] + W / 2 / scale) / grid) + 1) * grid:
            dr.line(tp([gx, gx], [c[1] - half[1] * 2, c[1] + half[1] * 2]), fill=(210, 222, 232))
        for gy in np.arange(math.floor((c[1] - top_h / 2 / scale) / grid),
                            math.ceil((c[1] + top_h / 2 / scale) / grid) + 1) * grid:
            dr.line(tp([c[0] - half[0] * 2, c[0] + half[0] * 2], [gy, gy]), fill=(210, 222, 232))
        if self.task == "path":
            dr.line(tp(self.paths[i][:, 0], self.paths[i][:, 1]), fill=(120, 120, 120), width=3)
        if self.task == "goto":
            (tx, ty), = tp(*self.targets[i])
            rr = max(3.0, self.tolerance * scale)
            dr.ellipse([tx - rr, ty - rr, tx + rr, ty + rr], outline=(200, 40, 40), width=2)
        if self.task == "cruise":
            (hx, hy), = tp(x[0], y[0])
            u = np.array([math.cos(self.heading_target[i]), math.sin(self.heading_target[i])])
            dr.line([(hx, hy), (hx + 40 * u[0], hy - 40 * u[1])], fill=(40, 160, 40), width=3)
        if len(trail) > 1:
            dr.line(tp(trail[:, 0], trail[:, 1]), fill=(70, 110, 200), width=1)
        bw = max(2, int(round(0.05 * scale)))
        dr.line(tp(x, y), fill=(30, 30, 30), width=bw, joint="curve")
        (hx, hy), = tp(x[0], y[0])
        dr.ellipse([hx - bw, hy - bw, hx + bw, hy + bw], fill=(200, 80, 0))
        if self.is3d:  # the side view: x horizontal, z up, the same scale
            dr.line([(0, top_h), (W, top_h)], fill=(60, 60, 60), width=2)
            side_h = H - top_h
            cz = z.mean()

            def sp(px, pz):
                return [(W / 2 + (a - c[0]) * scale, top_h + side_h / 2 - (b - cz) * scale)
                        for a, b in zip(np.atleast_1d(px), np.atleast_1d(pz))]

            dz = -self.depth_target[i]
            dr.line(sp([c[0] - 2 * half[0], c[0] + 2 * half[0]], [dz, dz]), fill=(200, 40, 40))
            dr.line(sp([c[0] - 2 * half[0], c[0] + 2 * half[0]], [0.0, 0.0]),
                    fill=(70, 110, 200))  # the starting depth
            if len(trail) > 1:
                dr.line(sp(trail[:, 0], trail[:, 2]), fill=(70, 110, 200), width=1)
            dr.line(sp(x, z), fill=(30, 30, 30), width=bw)
        dr.text((6, 4), "t = %.2f s  %s" % (self.t[i], self.task), fill=(0, 0, 0))
        return np.asarray(img, dtype=np.uint8).copy()
