# SPDX-License-Identifier: MIT
"""lighthill.Batch: n robots of one model stepped in lockstep by the library (lhBatchSim,
docs/api.md, Batch stepping), their state and inputs numpy views of shape (n, ...) of the C
arrays (docs/python.md, Batch)."""
import ctypes
import math
from ctypes import byref, c_void_p

import numpy as np

from . import _lib as L
from ._api import (_CTRL, _CTRL_NAME, _MAX_STEPS, Gait, Result, _errbuf, _finite, _gait_arg,
                   _gait_model_check, _integer, _model_arg, _ptr, _raise, _text)
from ._errors import GaitError, OptionError

_MAX_ROBOTS = 10000000  # a batch's most robots (its arrays are allocated at once)


class _Owner:
    """The lhBatchSim, freed when the Batch and every view of its arrays are gone (a view keeps
    it alive: close() cannot leave a view pointing at freed memory)."""

    __slots__ = ("p", "__weakref__")

    def __init__(self, p):
        self.p = p

    def __del__(self):
        p, self.p = getattr(self, "p", None), None
        if p is not None and L is not None and L.lh_batchsim_free is not None:
            L.lh_batchsim_free(p)

    def view(self, address, shape, ctype=ctypes.c_double):
        count = int(np.prod(shape)) if len(shape) else 1
        a = (ctype * max(count, 1)).from_address(address)
        a._owner = self
        return np.ctypeslib.as_array(a)[:count].reshape(shape)


def _dtype(S):
    """The numpy dtype of the ctypes Structure S, field by field at the C offsets."""
    names = [f[0] for f in S._fields_]
    return np.dtype({"names": names, "formats": [np.dtype(f[1]) for f in S._fields_],
                     "offsets": [getattr(S, k).offset for k in names],
                     "itemsize": ctypes.sizeof(S)})


def _structs(S, n, address, owner):
    """A writable structured numpy view of n structs S at address, keeping owner alive."""
    buf = (ctypes.c_char * (n * ctypes.sizeof(S))).from_address(address)
    buf._owner = owner
    return np.frombuffer(buf, dtype=_dtype(S))


def _values(name, x, n, integer=False):
    """x as a float64 array of shape (n,) (a number fills it): finite reals."""
    if isinstance(x, (str, bytes)):
        raise TypeError("%s: expected numbers, got %s" % (name, type(x).__name__))
    a = np.asarray(x)
    if a.dtype.kind == "b" or a.dtype.kind not in "iuf":
        raise TypeError("%s: expected real numbers, got dtype %s" % (name, a.dtype))
    if a.ndim == 0:
        a = np.full(n, float(a))
    if a.shape != (n,):
        raise ValueError("%s: expected shape (%d,), got %s" % (name, n, a.shape))
    a = a.astype(float)
    if not np.all(np.isfinite(a)):
        raise ValueError("%s: has a NaN or infinite entry" % name)
    return a


def _rows(name, x, shape):
    """x as a float64 array of the given shape (a number or one row broadcast): finite reals."""
    if isinstance(x, (str, bytes)):
        raise TypeError("%s: expected numbers, got %s" % (name, type(x).__name__))
    a = np.asarray(x)
    if a.dtype.kind == "b" or a.dtype.kind not in "iuf":
        raise TypeError("%s: expected real numbers, got dtype %s" % (name, a.dtype))
    try:
        a = np.broadcast_to(a, shape)
    except ValueError:
        raise ValueError("%s: expected shape %s (or one row), got %s" % (name, shape,
                                                                        a.shape)) from None
    a = a.astype(float)
    if not np.all(np.isfinite(a)):
        raise ValueError("%s: has a NaN or infinite entry" % name)
    return a


class Batch:
    """n robots of one model stepped together by the library (lhBatchSim): law and CPG gaits
    LH_BATCH_WIDTH robots at a time on the vector lanes of the sweeps, set points, torques and
    the ideal servo one robot at a time through lh_step, on `threads` OpenMP workers (None: the
    library's default, OMP_NUM_THREADS or every core). Each robot's state is bitwise what a
    Simulation with the same gait, control and inputs gives, whatever the threads, the lanes and
    the other robots.

    Views (numpy, shape (n, ...), of the C arrays; writing them changes the robots; they follow
    every step): q (n, nq), time (n,) s, pose (n, 3|7), twist (n, 3|6), r and rdot (n, njnt),
    cpg, ctrl (n, nmotor) set points in rad (control "setpoint"), tau (n, nmotor) motor torques
    in N m (control "torque"), status (n,) read-only (0: running; else the library's status that
    froze the robot). The gaits: freq (Hz), amp (rad), waves, turn, ramp (s) as arrays (n,)
    (read: copies; assign to set), set_gait(i, g).

    A robot that diverges (a non-finite or blown-up state, a singular inertia) keeps its last
    good state and time and is frozen: status[i] != 0, messages[i] says when and where; the
    others go on, their bits unchanged. reset() brings robots back."""

    def __init__(self, model, n, gait=None, threads=None, control="gait", lanes=True):
        self._model = _model_arg(model)
        n = _integer("n", n, 1, _MAX_ROBOTS)
        self._threads = self._threads_arg(threads)
        gaits = None
        if isinstance(gait, (list, tuple)):
            if len(gait) != n:
                raise ValueError("gait: %d gaits for %d robots" % (len(gait), n))
            gaits = [_gait_arg(self._model, g) for g in gait]
            g0 = gaits[0]
        else:
            g0 = _gait_arg(self._model, gait)
        for g in gaits or [g0]:
            _gait_model_check(self._model, g._c())
        out, err = c_void_p(), _errbuf()
        c0 = g0._c()
        st = L.lh_batchsim_new(self._model._p, n, byref(c0), self._threads, byref(out), err,
                               len(err))
        if st:
            _raise(st, _text(err), arg_error=lambda msg, s: ValueError(msg))
        self._own = _Owner(out)
        self._p = out
        if not isinstance(lanes, (bool, np.bool_)):
            raise TypeError("lanes: expected True or False")
        self._lanes = bool(lanes)
        self._configure()
        a = L.lh_batchsim_arrays(out)
        self.n, self._nq, self._nm, self._nj = a.n, a.nq, a.nmotor, a.njnt
        v = self._own.view
        self._q = v(a.q, (n, a.nq))
        self._time = v(a.time, (n,))
        self._ctrl = v(a.ctrl, (n, a.nmotor))
        self._tau = v(a.tau, (n, a.nmotor))
        self._mode = v(a.mode, (n,), ctypes.c_int32)
        self._status = v(a.status, (n,), ctypes.c_int32)
        self._status.flags.writeable = False
        self._gaits = _structs(L.lhGait, n, a.gait, self._own)  # the lhGait array
        lay = self._model._layout
        self._is3d = bool(L.lh_model_is_3d(self._model._p))
        np_, nt = (7, 6) if self._is3d else (3, 3)
        self._pose = self._q[:, lay.pose:lay.pose + np_]
        self._twist = self._q[:, lay.twist:lay.twist + nt]
        self._r = self._q[:, lay.r:lay.r + self._nj]
        self._rdot = self._q[:, lay.rdot:lay.rdot + self._nj]
        self._cpg = self._q[:, lay.cpg:lay.cpg + lay.ncpg]
        self._obs = (L.lhObs * n)()
        self._obs_view = _structs(L.lhObs, n, ctypes.addressof(self._obs), self._obs)
        self._rec = {}  # robot: its recording (record)
        if gaits is not None:
            for i, gi in enumerate(gaits):
                self._gaits[i] = np.frombuffer(bytes(gi._c()), dtype=self._gaits.dtype)[0]
            self.reset()
        self.control = control

    # -- set-up ---------------------------------------------------------------------------------

    @staticmethod
    def _threads_arg(threads):
        if threads is None:
            return 0
        return _integer("threads", threads, 1, 4096)

    def _configure(self):
        err = _errbuf()
        st = L.lh_batchsim_configure(self._p, self._threads, int(self._lanes), err, len(err))
        if st:
            _raise(st, _text(err), arg_error=lambda msg, s: ValueError(msg))

    def _live(self):
        if self._p is None:
            raise ValueError("the Batch is closed")
        return self._p

    @property
    def threads(self):
        """The OpenMP workers (None: the library's default); settable. The bits do not depend
        on it."""
        return self._threads or None

    @threads.setter
    def threads(self, threads):
        self._live()
        self._threads = self._threads_arg(threads)
        self._configure()

    model = property(lambda s: s._model, doc="the Model (the batch runs a copy of it)")
    nq = property(lambda s: s._nq, doc="state entries per robot")

    # -- views ----------------------------------------------------------------------------------

    def _state(name, doc):  # a settable view: b.r = values is b.r[:] = values (checked)
        def setter(s, values):
            s._live()
            view = getattr(s, "_" + name)
            view[...] = _rows(name, values, view.shape)
        return property(lambda s: getattr(s, "_" + name), setter, doc=doc)

    q = _state("q", "the states (n, nq) [pose | twist | r | rdot | CPG] (view; settable)")
    time = _state("time", "each robot's clock t, s (n,) (view; settable)")
    pose = _state("pose", "head x, y (m), yaw (rad), earth frame (n, 3) (view); a 3-D model: x, "
                  "y, z (m), unit quaternion q_w, q_x, q_y, q_z (n, 7)")
    twist = _state("twist", "head V_x, V_y (m/s), Omega_z (rad/s), head frame (n, 3) (view); a "
                   "3-D model: V, Omega (n, 6)")
    r = _state("r", "joint angles, rad (n, njnt) (view; joint j is r[:, j-1])")
    rdot = _state("rdot", "joint rates, rad/s (n, njnt) (view)")
    cpg = _state("cpg", "CPG states [phi | theta | theta_dot] (n, 6 nmotor) (view)")
    ctrl = _state("ctrl", "motor set points, rad (n, nmotor), read in control 'setpoint' (view)")
    tau = _state("tau", "motor torques, N m (n, nmotor), read in control 'torque' (view)")
    del _state

    @property
    def status(self):
        """Each robot's status (n,) int (read-only view): 0 running, else the library's status
        that froze it (-3 diverged, -4 singular)."""
        return self._status

    @property
    def ok(self):
        """Robots still running (n,) bool (a copy)."""
        return self._status == 0

    @property
    def messages(self):
        """Each robot's message (n,) list of str: "" while it runs, else what froze it (the
        library's: when and where)."""
        self._live()
        return [self.message(i) for i in range(self.n)]

    def message(self, i):
        """Robot i's message ("" while it runs)."""
        i = self._index(i)
        m = L.lh_batchsim_message(self._live(), i)
        return m.decode("utf-8", "replace") if m else ""

    def _index(self, i):
        i = _integer("i", i, -self.n, self.n - 1)
        return i + self.n if i < 0 else i

    # -- control and gaits ------------------------------------------------------------------------

    @property
    def control(self):
        """Each robot's control (a tuple of n names): "gait" (the gait law or CPG, then PD),
        "setpoint" (set points ctrl, rad, then PD), "torque" (motor torques tau, N m) or "ideal"
        (planar models). Set it with one name (every robot) or n names."""
        return tuple(_CTRL_NAME.get(int(m), "unknown") for m in self._mode)

    @control.setter
    def control(self, mode):
        self._live()
        modes = [mode] * self.n if isinstance(mode, str) else list(mode)
        if len(modes) != self.n:
            raise ValueError("control: %d names for %d robots" % (len(modes), self.n))
        codes = np.empty(self.n, dtype=np.int32)
        for i, m in enumerate(modes):
            if not isinstance(m, str) or m not in _CTRL:
                raise OptionError("control: %r is not 'gait', 'setpoint', 'torque' or 'ideal'"
                                  % (m,))
            codes[i] = _CTRL[m]
        for c in set(codes.tolist()):
            err = _errbuf()
            if L.lh_ctrl_check(self._model._p, int(c), err, len(err)):
                raise OptionError(_text(err))
        self._mode[:] = codes

    def set_gait(self, i, g):
        """Robot i's gait (a Gait), in force from its next step (its state, CPG included, is
        kept; reset(mask) starts it afresh)."""
        self._live()
        i = self._index(i)
        if not isinstance(g, Gait):
            raise TypeError("gait: expected a lighthill.Gait, got %s" % type(g).__name__)
        _gait_model_check(self._model, g._c())
        self._gaits[i] = np.frombuffer(bytes(g._c()), dtype=self._gaits.dtype)[0]

    def gait(self, i):
        """Robot i's gait (a Gait)."""
        self._live()
        i = self._index(i)
        return Gait._from_c(L.lhGait.from_buffer_copy(self._gaits[i].tobytes()))

    def _field(name, unit):
        def getter(s):
            return s._gaits[name].copy()

        def setter(s, values):
            s._live()
            s._gaits[name] = _values(name, values, s.n)
        return property(getter, setter, doc="each robot's gait %s, %s (n,): a copy; assign an "
                        "array or a number to set it (checked with dt at the next step)"
                        % (name, unit))

    freq = _field("freq", "Hz")
    amp = _field("amp", "rad")
    waves = _field("waves", "body waves")
    turn = _field("turn", "the offset alpha of (21), 1")
    ramp = _field("ramp", "s")
    del _field

    # -- running ----------------------------------------------------------------------------------

    def step(self, dt=5e-4, n=1, mask=None):
        """n RK4 steps of dt seconds of every running robot (lh_batchsim_step), or of those of
        mask (a bool array (n,) or indices; the others are left as they are). A gait the model
        or dt refuses (lh_run_check, checked when a robot's gait or dt changes) raises GaitError
        naming the robot, before any step. A robot that diverges is frozen (status, messages);
        the call does not raise for it."""
        p = self._live()
        act = None if mask is None else np.ascontiguousarray(self._mask(mask), dtype=np.uint8)
        if type(dt) is not float:
            dt = _finite("dt", dt, GaitError)
        elif not math.isfinite(dt):
            raise GaitError("dt: %r is not a finite number" % dt)
        if type(n) is not int or n < 0 or n > _MAX_STEPS:
            n = _integer("n", n, 0, _MAX_STEPS)
        if self._rec:
            return self._step_recording(dt, n, act)
        err = _errbuf()
        st = L.lh_batchsim_step(p, dt, n, None if act is None else _ptr(act), err, len(err))
        if st:
            _raise(st, _text(err))

    def reset(self, mask=None, noise=0.0, seed=None, gait=None):
        """Robots of mask back to rest (lh_data_reset): head at the origin along +x, r = rdot
        = 0, t = 0, CPG at its start, ctrl = tau = 0, status running; each keeps its gait (or
        gets gait, a Gait) and its control. mask: None (all), a bool array (n,) or robot
        indices. noise > 0: then each reset robot's r (rad) and rdot (rad/s) get independent
        uniform noise in [-noise, noise], drawn from numpy's default_rng(seed) robot by robot in
        index order (the same seed, the same numbers)."""
        p = self._live()
        sel = self._mask(mask)
        noise = _finite("noise", noise)
        if noise < 0:
            raise ValueError("noise: %g must be >= 0" % noise)
        if seed is not None and not isinstance(seed, np.random.Generator):
            seed = _integer("seed", seed, 0, 2 ** 63 - 1, (0, 2 ** 64 - 1))
        g = None
        if gait is not None:
            if not isinstance(gait, Gait):
                raise TypeError("gait: expected a lighthill.Gait, got %s" % type(gait).__name__)
            _gait_model_check(self._model, gait._c())
            g = gait._c()
        m = np.ascontiguousarray(sel, dtype=np.uint8)
        err = _errbuf()
        st = L.lh_batchsim_reset(p, _ptr(m), byref(g) if g is not None else None, err, len(err))
        if st:
            _raise(st, _text(err))
        if noise > 0:
            rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
            idx = np.nonzero(sel)[0]
            u = rng.uniform(-noise, noise, size=(idx.size, 2, self._nj))
            self._r[idx] += u[:, 0]
            self._rdot[idx] += u[:, 1]
        for i in np.nonzero(sel)[0]:
            if int(i) in self._rec:
                self._rec[int(i)]["restart"] = True

    def _mask(self, mask):
        if mask is None:
            return np.ones(self.n, dtype=bool)
        a = np.asarray(mask)
        if a.dtype == bool:
            if a.shape != (self.n,):
                raise ValueError("mask: expected shape (%d,), got %s" % (self.n, a.shape))
            return a.copy()
        if a.dtype.kind not in "iu" or a.ndim > 1:
            raise TypeError("mask: expected a bool array (n,) or robot indices, got %s %s"
                            % (a.dtype, a.shape))
        a = a.reshape(-1)
        if a.size and (a.min() < -self.n or a.max() >= self.n):
            raise ValueError("mask: a robot index outside 0..%d" % (self.n - 1))
        out = np.zeros(self.n, dtype=bool)
        out[a] = True
        return out

    def observe(self):
        """Observables of every robot at its state, as arrays (n, ...): the fields of
        Simulation.observe() (lh_observe: kinetic, spring, energy (J), impulse (n, 3), p_motor,
        p_spring, p_drag, p_caudal, p_motor_positive (W), thrust (n, 4, 2), thrust_z (n, 4) (N),
        max_motor_torque (N m), saturated (int; -1 and NaN elsewhere where the library refuses a
        state), immersed_fraction, ground_normal, ground_friction (N)), and the state's: time (s), pose, twist, r, rdot (copies), vel (n, 2|3) the
        head's earth-frame velocity (m/s), speed (n,) its norm (m/s), yaw (rad)."""
        p = self._live()
        L.lh_batchsim_observe(p, ctypes.addressof(self._obs))
        o = self._obs_view
        pose, tw = self._pose.copy(), self._twist.copy()
        if self._is3d:
            w, x, y, z = pose[:, 3], pose[:, 4], pose[:, 5], pose[:, 6]
            R = np.empty((self.n, 3, 3))
            R[:, 0] = np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z),
                                2 * (x * z + w * y)], 1)
            R[:, 1] = np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z),
                                2 * (y * z - w * x)], 1)
            R[:, 2] = np.stack([2 * (x * z - w * y), 2 * (y * z + w * x),
                                1 - 2 * (x * x + y * y)], 1)
            vel = np.einsum("nij,nj->ni", R, tw[:, :3])
            yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
        else:
            c, s = np.cos(pose[:, 2]), np.sin(pose[:, 2])
            vel = np.stack([c * tw[:, 0] - s * tw[:, 1], s * tw[:, 0] + c * tw[:, 1]], 1)
            yaw = pose[:, 2].copy()
        return Result(kinetic=o["kinetic"].copy(), spring=o["spring"].copy(),
                      energy=o["kinetic"] + o["spring"], impulse=o["impulse"].copy(),
                      p_motor=o["p_motor"].copy(), p_spring=o["p_spring"].copy(),
                      p_drag=o["p_drag"].copy(), p_caudal=o["p_caudal"].copy(),
                      thrust=o["thrust"].copy(), thrust_z=o["thrust_z"].copy(),
                      max_motor_torque=o["max_motor_torque"].copy(),
                      p_motor_positive=o["p_motor_positive"].copy(),
                      saturated=o["saturated"].astype(int),
                      immersed_fraction=o["immersed_fraction"].copy(),
                      ground_normal=o["ground_normal"].copy(),
                      ground_friction=o["ground_friction"].copy(), time=self._time.copy(), pose=pose,
                      twist=tw, r=self._r.copy(), rdot=self._rdot.copy(), vel=vel,
                      speed=np.hypot.reduce(vel, axis=1) if vel.shape[1] else vel, yaw=yaw)

    def _observed(self, name):
        """One field of lh_batchsim_observe's, (n, ...) (a copy): observe() without the rest."""
        L.lh_batchsim_observe(self._live(), ctypes.addressof(self._obs))
        return self._obs_view[name].copy()

    def _robot(self, i):
        """Robot i's lhData (the arrays' values for it), for the library's readers."""
        return L.lh_batchsim_robot(self._live(), i)

    def _simulation(self, i):
        """A Simulation on robot i's lhData (the arrays' values for it now; a step updates it),
        for reading: the batch's arrays stay its inputs (what the Simulation writes is not seen
        by the batch)."""
        from ._api import Simulation
        return Simulation._borrow(self._model, self._robot(self._index(i)), self._own)

    def midline(self, i):
        """Robot i's midline (lh_midline): (x, y) earth positions (m) head to tail tip."""
        i = self._index(i)
        mp = self._model._p
        x, y, a = (np.zeros(L.lh_midline_size(mp)) for _ in range(3))
        k = L.lh_midline(mp, self._robot(i), _ptr(x), _ptr(y), _ptr(a))
        return x[:k], y[:k]

    def midline3d(self, i):
        """Robot i's 3-D midline (lh_midline3d): (x, y, z), m; z = 0 for a planar model."""
        i = self._index(i)
        mp = self._model._p
        x, y, z, a = (np.zeros(L.lh_midline_size(mp)) for _ in range(4))
        k = L.lh_midline3d(mp, self._robot(i), _ptr(x), _ptr(y), _ptr(z), _ptr(a))
        return x[:k], y[:k], z[:k]

    # -- recordings -------------------------------------------------------------------------------

    def record(self, i, fps=25.0):
        """Start recording robot i: a frame now and, as the batch steps, one at the first step
        that reaches each t0 + k / fps (step() splits its steps there: the bits are those of an
        unsplit call). recording(i) gives what was recorded as a RecordingResult (save(path)
        writes the recording JSON of `lighthill view` and `animate`)."""
        self._live()
        i = self._index(i)
        fps = _finite("fps", fps, GaitError)
        if not (0 < fps <= 240):
            raise GaitError("fps: %g frames/s must be > 0 and <= 240" % fps)
        self._rec[i] = {"interval": 1.0 / fps, "fps": fps, "t": [], "x": [], "y": [], "z": [],
                        "thrust": [], "dt": float("nan"), "restart": True}
        self._frame(i)

    def _frame(self, i):
        rec = self._rec[i]
        if rec.pop("restart", False):
            rec["t0"] = float(self._time[i])
            rec["k"] = 0
        d = self._robot(i)
        mp = self._model._p
        o = L.lhObs()
        th = np.full((4, 2), np.nan)
        if L.lh_observe(mp, d, byref(o)) == 0:
            th = np.array([o.thrust[c][:] for c in range(4)])
        x, y, z = self.midline3d(i)
        rec["t"].append(float(self._time[i]))
        rec["x"].append(x)
        rec["y"].append(y)
        rec["z"].append(z)
        rec["thrust"].append(th)
        rec["k"] += 1

    def _step_recording(self, dt, n, act):
        err = _errbuf()
        left = n
        for rec in self._rec.values():
            rec["dt"] = dt
        while left > 0:
            k = left  # steps to the next frame of any recorded running robot
            for i, rec in self._rec.items():
                if self._status[i] == 0 and (act is None or act[i]):
                    t_next = rec["t0"] + rec["k"] * rec["interval"]
                    k = min(k, max(1, int(math.ceil((t_next - self._time[i]) / dt - 1e-9))))
            st = L.lh_batchsim_step(self._live(), dt, k, None if act is None else _ptr(act),
                                    err, len(err))
            if st:
                _raise(st, _text(err))
            left -= k
            for i, rec in self._rec.items():
                t_next = rec["t0"] + rec["k"] * rec["interval"]
                if (self._status[i] == 0 and (act is None or act[i])
                        and self._time[i] >= t_next - 1e-9 * dt):
                    self._frame(i)

    def recording(self, i, stop=False):
        """What record(i) recorded: a RecordingResult with the fields of lighthill.record's
        (t (frames,) s, x, y (and z for a 3-D model) (frames, vertices) m, thrust (frames, 4, 2)
        N, the gait robot i has now; periods empty and speed NaN: a batch does not measure
        periods). stop=True ends the recording."""
        self._live()
        i = self._index(i)
        if i not in self._rec:
            raise ValueError("recording: robot %d is not being recorded (record(%d) first)"
                             % (i, i))
        rec = self._rec.pop(i) if stop else self._rec[i]
        from ._recording import RecordingResult
        g = self.gait(i)._c()
        nv = len(rec["x"][0])
        t = np.array(rec["t"])
        dt = rec["dt"] if math.isfinite(rec["dt"]) else 5e-4
        out = RecordingResult(
            format="lighthill recording", version=1, model=self._model.name,
            body_length=float(self._model.total_length),
            gait={"freq_hz": g.freq, "amp_deg": g.amp * 180.0 / math.pi, "waves": g.waves,
                  "turn": g.turn, "ramp_s": g.ramp, "controller": "cpg" if g.cpg else "law"},
            dt=dt, duration=max(float(t[-1] - t[0]), dt), t_end=float(t[-1]),
            interval=rec["interval"], fps=rec["fps"], speed=float("nan"), status="short",
            frames=len(t), vertices=nv, t=t, x=np.array(rec["x"]), y=np.array(rec["y"]),
            thrust=np.array(rec["thrust"]), periods=[])
        if self._is3d:
            out["z"] = np.array(rec["z"])
        return out

    # -- the end ----------------------------------------------------------------------------------

    def close(self):
        """Release the batch (its memory goes with the last view of its arrays); any later call
        raises ValueError."""
        self._p = None
        self._own = None
        self._rec = {}

    def __enter__(self):
        return self

    def __exit__(self, *args):
        self.close()

    def __len__(self):
        return self.n

    def __repr__(self):
        if self._p is None:
            return "<lighthill.Batch (closed)>"
        return "<lighthill.Batch of %d %s robots, %d running>" % (
            self.n, self._model.name, int(np.count_nonzero(self._status == 0)))
