# SPDX-License-Identifier: MIT
"""Runs of one gait: swim, the forward dynamics (accel, accel3d), Simulation (stepping, controls,
observables), the one-cycle experiments (lateral, thrust_cycle) and record."""
import ctypes
import math
import threading
from ctypes import byref, c_long

import numpy as np

from . import _lib as L
from ._errors import GaitError, OptionError
from ._common import (THRUST_COMPONENTS, _C_LONG, _Borrowed, _Data, _MAX_STEPS, _array, _check,
                      _errbuf, _finite, _integer, _ptr, _raise, _status_text, _text, _warning_names)
from ._results import LateralResult, Result, SwimResult, _POWERS, _nan_if_not_finite
from ._model import (Gait, _gait_arg, _gait_model_check, _model_arg, _run_check, _run_check_opts,
                     _run_opts, _saturated, _servo_check)


# ---- one run --------------------------------------------------------------------------------------
def swim(model, gait=None, duration=10.0, dt=5e-4, stop_distance=0.0, integrator="rk4", rtol=None,
         atol=None, servo="pd", saturate=False):
    """Swim from rest with one gait (lh_run_experiment); the fields of `lighthill swim --json`.
    integrator: "rk4" (fixed step dt, the default) or "dp54" (adaptive Dormand-Prince 5(4) with
    rtol, atol; dt is then the output interval), as `lighthill swim --integrator`. servo: "pd"
    (the PD law, default) or "ideal" (the motors on the set points, the torques they take
    reported), as `--servo`; saturate=True cuts the PD torque to the model's limits (`--saturate`).

    Returns a SwimResult (docs/python.md, The names of the results): speed_mps, speed_head_mps
    (m/s), x, y (m), yaw (rad), direction (2,), thrust_reactive_n, thrust_caudal_n,
    thrust_lateral_n, thrust_axial_n (N, period means along direction), max_motor_torque_nm
    (N m), exceeds_torque_limit (bool: the peak exceeds the servo limit), radius_m (m), periods,
    t_end_s (s), power_motor_w, power_motor_positive_w, power_drag_w, power_caudal_w,
    power_spring_w (W, last full period's means), cost_of_transport, energy_per_m_j (J/m),
    efficiency, saturated_fraction, warnings (the names of docs/file-formats.md, Warnings: what
    makes the speed no cruising speed), for a 3-D model z (m), pitch, roll (rad, Z-Y-X) and quat
    (4,) of the final head pose, plus model, gait, dt_s, duration_s (s), status: "ok", or
    "short" (as the CLI) when the run held no full period (it is shorter than one period plus
    the start-up): then the speeds, direction, thrusts, torque, powers and the rates per metre
    are NaN and exceeds_torque_limit None, as the CLI's JSON has null. The 1.x names (speed,
    thrust {...}, torque_limited, ...) answer with a DeprecationWarning.
    NaN where the CLI's JSON has null (any non-finite value). GaitError when lh_run_check refuses
    the gait or dt, OptionError an option (lh_run_limits_check, the integrator or servo for this
    model); DivergedError when a step diverges.
    """
    o = _run_opts(duration, dt, stop_distance, integrator, rtol, atol, servo)
    _servo_check(servo, saturate)
    model = _saturated(_model_arg(model), saturate)
    gait = _gait_arg(model, gait)
    g = gait._c()
    _run_check_opts(model, g, o)
    d = _Data(model)
    r = L.lhExpResult()
    st = L.lh_run_experiment(model._p, d._p, byref(g), byref(o), None, None, byref(r))
    if st:
        _raise(st, _data_msg(d), _data_time(d))
    res = r.res
    status = L.lh_sweep_status(byref(r)).decode()  # "ok", "drift", or "short": no full period
    full = status != "short"

    def f(v):  # the period's values: NaN without a full period (the CLI's null)
        return _nan_if_not_finite(v) if full else float("nan")

    g = _nan_if_not_finite
    out = SwimResult(
        model=model.name, gait=gait, dt_s=o.dt, duration_s=o.duration, t_end_s=g(res.t_end),
        speed_mps=f(res.speed), speed_head_mps=f(res.speed_head), x=g(res.x), y=g(res.y),
        yaw=g(res.yaw))
    if model.is_3d:  # as swim --json (docs/3d.md): depth, pitch, roll (Z-Y-X), quaternion
        pos, quat, ypr = np.zeros(3), np.zeros(4), np.zeros(3)
        L.lh_head_pose(model._p, d._p, _ptr(pos), _ptr(quat), _ptr(ypr))
        out.update(z=float(pos[2]), pitch=float(ypr[1]), roll=float(ypr[2]), quat=quat)
    u = model.current
    if np.any(u != 0):  # as swim --json: the last period's displacement less u T, over T
        out["speed_water_mps"] = f(r.last.speed_water)
    if model.surface is not None or model.has_ground:  # as swim --json: the environment's
        ob = L.lhObs()  # the final immersion (lh_observe), the last period's contact means
        ok = L.lh_observe(model._p, d._p, byref(ob)) == 0
        out.update(immersed_fraction=g(ob.immersed_fraction) if ok else float("nan"),
                   ground_normal_n=f(r.last.ground_normal),
                   ground_friction_n=f(r.last.ground_friction))
    out["direction"] = np.array([f(res.dir[0]), f(res.dir[1])])
    out.update(("thrust_%s_n" % k, f(res.thrust[i])) for i, k in enumerate(THRUST_COMPONENTS))
    out.update(max_motor_torque_nm=f(res.max_motor_torque),
               exceeds_torque_limit=bool(r.torque_limited) if full else None,
               radius_m=g(res.radius), periods=int(res.periods), status=status,
               integrator=integrator)
    out.update(("power_%s_w" % k, f(getattr(r.last, "power_" + k))) for k in _POWERS)
    out.update(cost_of_transport=f(r.last.cost_of_transport),
               energy_per_m_j=f(r.last.energy_per_m), efficiency=f(r.last.efficiency),
               saturated_fraction=f(r.last.saturated_fraction), rhs_evals=int(res.rhs_evals),
               steps=int(res.steps), rejected=int(res.rejected),
               warnings=_warning_names(r.warnings))
    return out


def _data_msg(d):
    return _text(ctypes.string_at(d.addr(L.DATA_OFFSETS.msg), L.LH_ERRLEN))


def _data_time(d):
    return float(ctypes.c_double.from_address(d.addr(L.DATA_OFFSETS.time)).value)


# ---- forward dynamics -----------------------------------------------------------------------------
def accel(model, r, rdot, eta0, tau=None, rddot=None):
    """Forward or hybrid dynamics (lh_accel, lh_accel_hybrid), as `lighthill accel`.

    r (n,) rad, rdot (n,) rad/s, eta0 (6,) the head twist (V_x, V_y, V_z, W_x, W_y, W_z) in the
    head frame (m/s, rad/s; the model is planar: V_z = W_x = W_y = 0), tau (n,) total torque on
    each joint, N m, applied as given (no PD, no springs). Returns (eta0_dot (6,) m/s^2, rad/s^2,
    rddot (n,) rad/s^2). Use model.with_hydro(...) to switch fluid terms off.

    With rddot (n,) (rad/s^2; None or NaN where the torque is given, tau None or NaN where the
    acceleration is imposed; exactly one of the two per joint): hybrid dynamics, returning
    (eta0_dot, rddot, tau) for all joints (docs/conventions.md, Imposed motions).

    DivergedError when an output is not finite (an extreme state or torque overflows it;
    lh_accel_output_check, as `lighthill accel` exits 1).
    """
    model = _model_arg(model)
    n = model.njnt
    r = _array("r", r, n)
    rdot = _array("rdot", rdot, n)
    eta0 = _array("eta0", eta0, 6)
    if eta0[2] != 0 or eta0[3] != 0 or eta0[4] != 0:
        raise ValueError("eta0[2..4] (V_z, W_x, W_y) must be 0: the model swims in a plane")
    d = _Data(model)
    eta0_dot = np.zeros(6)
    if rddot is None:
        tau = _array("tau", tau, n)
        out = np.zeros(n)
        st = L.lh_accel(model._p, d._p, _ptr(r), _ptr(rdot), _ptr(eta0), _ptr(tau),
                        _ptr(eta0_dot), _ptr(out))
        if st:
            _raise(st, _data_msg(d))
        _accel_output_check(model, eta0_dot, out, tau)
        return eta0_dot, out

    t, q, imposed = _hybrid_args(n, tau, rddot)
    st = L.lh_accel_hybrid(model._p, d._p, _ptr(r), _ptr(rdot), _ptr(eta0), _ptr(imposed),
                           _ptr(t), _ptr(q), _ptr(eta0_dot))
    if st:
        _raise(st, _data_msg(d))
    _accel_output_check(model, eta0_dot, q, t)
    return eta0_dot, q, t


def _hybrid_args(n, tau, rddot):
    """(tau, rddot, imposed) of hybrid dynamics: None or NaN where the other is given."""
    def given(name, v):
        a = np.full(n, np.nan) if v is None else np.array(
            [np.nan if x is None else x for x in v], dtype=float)
        if a.shape != (n,):
            raise ValueError("%s: expected %d entries, got shape %s" % (name, n, a.shape))
        if np.isinf(a).any():
            raise ValueError("%s: entries must be finite numbers, or None/NaN" % name)
        return np.ascontiguousarray(a)

    t = given("tau", tau)
    q = given("rddot", rddot)
    imp = ~np.isnan(q)
    bad = np.flatnonzero(imp == ~np.isnan(t))
    if bad.size:
        raise ValueError("joint %d: give exactly one of tau and rddot (the other None)"
                         % (bad[0] + 1))
    return t, q, np.ascontiguousarray(imp.astype(np.intc))


def _accel_output_check(model, eta0_dot, rddot, tau):
    err = _errbuf()
    st = L.lh_accel_output_check(model._p, _ptr(eta0_dot), _ptr(rddot), _ptr(tau), err,
                                 len(err))
    if st:
        _raise(st, _text(err))


def accel3d(model, r, rdot, eta0, tau=None, quat0=None, rddot=None):
    """Forward dynamics in 3-D with the head's orientation (lh_accel3d, docs/3d.md): any model,
    through the 3-D path, as `lighthill accel` on a 3-D model. r (n,) rad, rdot (n,) rad/s, eta0
    (6,) the head twist (V_x, V_y, V_z m/s, Omega_x, Omega_y, Omega_z rad/s) in the head frame,
    all six entries free; tau (n,) total torque on each joint, N m; quat0 (4,) the head's
    orientation, earth from head (w, x, y, z; None: level, (1, 0, 0, 0); any finite non-zero
    one, however small or large its entries): it sets the direction
    of gravity in the head frame (normalised here; a zero or non-finite one is refused). Returns
    (eta0_dot (6,) m/s^2, rad/s^2 in the head frame, rddot (n,) rad/s^2). DivergedError when an
    output is not finite (lh_accel_output_check, as `lighthill accel` exits 1).

    With rddot (n,) (rad/s^2; None or NaN where the torque is given, tau None or NaN where the
    acceleration is imposed; exactly one of the two per joint): hybrid dynamics in 3-D
    (lh_accel3d_hybrid), returning (eta0_dot, rddot, tau) for all joints, as accel(rddot=) in
    the plane (docs/conventions.md, Imposed motions)."""
    model = _model_arg(model)
    n = model.njnt
    r = _array("r", r, n)
    rdot = _array("rdot", rdot, n)
    eta0 = _array("eta0", eta0, 6)
    if rddot is not None:
        tau, rddot, imposed = _hybrid_args(n, tau, rddot)
    else:
        tau = _array("tau", tau, n)
    q = None
    if quat0 is not None:
        q = _array("quat0", quat0, 4)
        if not np.any(q):  # (the library scales q: 1e-300 or 1e308 entries are fine)
            raise ValueError("quat0: a zero quaternion is no orientation")
    d = _Data(model)
    eta0_dot, out = np.zeros(6), np.zeros(n)
    if rddot is not None:
        st = L.lh_accel3d_hybrid(model._p, d._p, _ptr(r), _ptr(rdot), _ptr(eta0),
                                 None if q is None else _ptr(q), _ptr(imposed), _ptr(tau),
                                 _ptr(rddot), _ptr(eta0_dot))
        if st:
            _raise(st, _data_msg(d), arg_error=lambda msg, st: ValueError(msg))
        _accel_output_check(model, eta0_dot, rddot, tau)
        return eta0_dot, rddot, tau
    st = L.lh_accel3d(model._p, d._p, _ptr(r), _ptr(rdot), _ptr(eta0),
                      None if q is None else _ptr(q), _ptr(tau), _ptr(eta0_dot), _ptr(out))
    if st:
        _raise(st, _data_msg(d), arg_error=lambda msg, st: ValueError(msg))
    _accel_output_check(model, eta0_dot, out, tau)
    return eta0_dot, out


# ---- a simulation stepped from Python -------------------------------------------------------------
_CTRL = {"gait": L.LH_CTRL_GAIT, "setpoint": L.LH_CTRL_SETPOINT, "torque": L.LH_CTRL_TORQUE,
         "ideal": L.LH_CTRL_IDEAL}
_CTRL_NAME = {v: k for k, v in _CTRL.items()}


class Simulation:
    """A simulation (an lhData of the library's, sized to the model) stepped from Python.

    The array attributes (q, r, rdot, pose, twist, cpg, ctrl, tau, rd) are numpy views of the C
    state, not copies: they follow every step, writing q, r, ... changes the state, and they stay
    valid as long as you hold them (they keep the buffer alive), across reset().

    Settable: the state q, r, rdot, pose, twist, cpg and the inputs ctrl (sim.pose = [...] or
    sim.pose[:] = [...], the same; a number fills the array; the length must match), time, gait
    and control. Read-only: tau and rd (outputs of the last evaluation) and model.

    Threads: step, forward, observe, reset and the other methods that run the library hold the
    simulation's lock, so two threads stepping one simulation take turns and no step is lost (the
    order of their steps is the threads'). Writing the state or the inputs while another thread
    steps is not locked: do that from the stepping thread.
    """

    def __init__(self, model, gait=None):
        self._model = _model_arg(model)
        self._bind(_Data(self._model))
        self.reset(gait)

    @classmethod
    def _borrow(cls, model, address, owner):
        """A Simulation on an lhData that owner holds (a Batch's robot), not reset."""
        s = cls.__new__(cls)
        s._model = model
        s._bind(_Borrowed(address, owner))
        return s

    def _bind(self, d):
        self._d = d
        self._dp = self._d._p
        self._mp = self._model._p
        off, lay = L.DATA_OFFSETS, self._model._layout
        n, M, d = self._model.njnt, self._model.nmotor, self._d

        def view(offset, count, writable=True, skip=0):  # the array a pointer field points to
            a = d.array(offset, skip + count)[skip:]
            a.flags.writeable = writable
            return a

        self._q = view(off.q, lay.nq)
        self._r = self._q[lay.r:lay.r + n]
        self._rdot = self._q[lay.rdot:lay.rdot + n]
        # a 3-D model (docs/3d.md): pose (x, y, z, q_w, q_x, q_y, q_z), twist (V, Omega)
        is3d = bool(L.lh_model_is_3d(self._mp))
        self._pose = self._q[lay.pose:lay.pose + (7 if is3d else 3)]
        self._twist = self._q[lay.twist:lay.twist + (6 if is3d else 3)]
        self._cpg = self._q[lay.cpg:lay.cpg + lay.ncpg]
        self._ctrl = view(off.ctrl, M, skip=1)  # ctrl[1..M]
        self._tau = view(off.tau, n, False, skip=1)  # tau[1..n]
        self._rd = view(off.rd, M, False, skip=1)  # rd[1..M]
        self._time = d.view(d.addr(off.time), 1)  # time: one double in the struct
        self._mode = d.view(d.addr(off.ctrl_mode), 1, ctypes.c_int32)
        self._checked = None  # (dt, gait bytes) that passed lh_run_check
        self._lock = threading.Lock()  # the library calls on this lhData, one at a time

    model = property(lambda s: s._model, doc="the Model (fixed for the simulation's life)")

    def reset(self, gait=None):
        """Back to rest (lh_data_reset): head at the origin along +x, r = rdot = 0, t = 0, the
        gait (default: the model's) in force, control "gait", ctrl = 0. GaitError for a gait law
        the model has no motor for (lh_gait_model_check)."""
        g = _gait_arg(self.model, gait)._c()
        _gait_model_check(self.model, g)
        with self._lock:
            st = L.lh_data_reset(self._mp, self._dp, byref(g))
            if st:
                _raise(st, self.message)
            self._checked = None

    def step(self, dt=5e-4, n=1):
        """n RK4 steps of dt seconds (lh_step; n at most 1e9 a call, a run's limit
        LH_MAX_STEPS: call again to go on). The first step of a new dt or gait is checked by
        lh_run_check (GaitError). DivergedError if a step diverges: the state is the last good
        one, sim.time its time."""
        if type(dt) is not float or dt != self._checked:  # (NaN != NaN: checked below)
            dt = _finite("dt", dt, GaitError)
            if self._checked != dt:  # reset and the gait setter forget it
                _run_check(self.model, self._gait_c(), dt)
                self._checked = dt
        if type(n) is not int or n < 0 or n > _MAX_STEPS:
            n = _integer("n", n, 0, _MAX_STEPS)  # at most a run's steps (LH_MAX_STEPS) a call
        step, mp, dp = L.lh_step, self._mp, self._dp
        with self._lock:
            if n == 1:  # the common case from a control loop
                st = step(mp, dp, dt)
                if st:
                    _raise(st, self.message, self.time)
                return
            for _ in range(n):
                st = step(mp, dp, dt)
                if st:
                    _raise(st, self.message, self.time)

    def _gait_c(self):
        return L.lhGait.from_address(self._d.addr(L.DATA_OFFSETS.gait))

    @property
    def gait(self):
        """The gait in force (lhData.gait). Setting it (a Gait) changes it from the next step on
        (the state, CPG included, is kept): e.g. sim.gait = sim.gait.replace(turn=0.2)."""
        return Gait._from_c(self._gait_c())

    @gait.setter
    def gait(self, g):
        if not isinstance(g, Gait):
            raise TypeError("gait: expected a lighthill.Gait, got %s" % type(g).__name__)
        _gait_model_check(self.model, g._g)
        ctypes.memmove(self._d.addr(L.DATA_OFFSETS.gait), ctypes.addressof(g._g),
                       ctypes.sizeof(L.lhGait))
        self._checked = None

    @property
    def control(self):
        """How the motors are driven: "gait" (set points of the gait law or CPG, then PD),
        "setpoint" (set points sim.ctrl, rad, then PD), "torque" (motor torques sim.ctrl, N m;
        the springs stay passive) or "ideal" (the motors follow the gait's set points exactly,
        their torques solved for; start them on the set points, as swim(servo="ideal") does;
        planar and 3-D models)."""
        return _CTRL_NAME.get(int(self._mode[0]), "unknown (%d)" % int(self._mode[0]))

    @control.setter
    def control(self, mode):
        if not isinstance(mode, str):
            raise TypeError("control: expected 'gait', 'setpoint', 'torque' or 'ideal'")
        if mode not in _CTRL:
            raise OptionError("control: %r is not 'gait', 'setpoint', 'torque' or 'ideal'"
                              % mode)
        err = _errbuf()
        _check(L.lh_ctrl_check(self._mp, _CTRL[mode], err, len(err)), err, OptionError)
        self._mode[0] = _CTRL[mode]

    @property
    def ctrl(self):
        """Set points (rad) or torques (N m) of motors 1..M (lhData.ctrl[1..M]), held over each
        step: a writable view; assign with sim.ctrl[:] = values."""
        return self._ctrl

    @ctrl.setter
    def ctrl(self, values):
        self._set("ctrl", self._ctrl, values)

    @staticmethod
    def _set(name, view, values):
        """view[:] = values (checked: finite reals, the view's length; a number fills it)."""
        view[:] = _array(name, np.broadcast_to(values, view.shape) if np.ndim(values) == 0
                         else values, view.shape[0])

    @property
    def time(self):
        """t, s."""
        return float(self._time[0])

    @time.setter
    def time(self, t):
        self._time[0] = _finite("time", t)

    def _state(name, doc):  # a settable view of the state: sim.r = values is sim.r[:] = values
        def setter(s, values):
            Simulation._set(name, getattr(s, "_" + name), values)
        return property(lambda s: getattr(s, "_" + name), setter, doc=doc)

    def _output(name, doc):  # a read-only view: assigning it is an AttributeError that says so
        def setter(s, values):
            raise AttributeError("%s: an output of the last evaluation (read-only); set the state "
                                 "(q, r, rdot, pose, twist, cpg) or the inputs (ctrl, control)"
                                 % name)
        return property(lambda s: getattr(s, "_" + name), setter, doc=doc)

    q = _state("q", "the whole state [pose | twist | r | rdot | CPG] (view; settable)")
    r = _state("r", "joint angles r_1..r_n, rad (view; joint j is r[j-1]; settable)")
    rdot = _state("rdot", "joint rates, rad/s (view; settable)")
    pose = _state("pose", "head x, y (m), yaw (rad), earth frame (view; settable); a 3-D model: "
                  "x, y, z (m), unit quaternion q_w, q_x, q_y, q_z (docs/3d.md)")
    twist = _state("twist", "head V_x, V_y (m/s), Omega_z (rad/s), head frame (view; settable); "
                   "a 3-D model: V (3, m/s), Omega (3, rad/s)")
    cpg = _state("cpg", "CPG state [phi | theta | theta_dot] (view; settable)")
    tau = _output("tau", "torques of the last evaluation, joints 1..n, N m (read-only view; "
                  "after step: its last RK4 stage)")
    rd = _output("rd", "motor set points of the last evaluation, rad (read-only view)")
    del _state, _output
    message = property(lambda s: _data_msg(s._d), doc="the library's last error message")

    def forward(self):
        """Run the pipeline once at the current state (lh_forward): refreshes tau and rd for the
        state itself; returns qdot (nq,)."""
        qdot = np.zeros(self.model.nq)
        with self._lock:
            st = L.lh_forward(self._mp, self._dp, self.time, _ptr(self._q), _ptr(qdot))
        if st:
            _raise(st, self.message or _status_text(st), self.time)
        return qdot

    def observe(self):
        """Observables at the current state (lh_observe; runs the pipeline once, refreshing tau):
        kinetic, spring, energy (J), impulse (3,) (P_x, P_y N s, L_z N m s), p_motor, p_spring,
        p_drag, p_caudal (W), thrust (4, 2) earth-frame force vectors (reactive body, caudal,
        lateral drag, axial drag; N; horizontal components), thrust_z (4,) their vertical (earth
        z, up) components (N; 0 for a planar model), max_motor_torque (N m), p_motor_positive (W,
        the sum over motors of max(Gamma_j rdot_j, 0): the power the motors give), saturated
        (int: the motors whose torque the servo's limits cut at this state; 0 without
        saturation), immersed_fraction (the immersed part of the robot's volume; 1 without a
        surface), ground_normal and ground_friction (N, the sums of the ground's normal forces
        and of its friction forces' magnitudes; 0 without a ground): every field of lhObs."""
        o = L.lhObs()
        with self._lock:
            st = L.lh_observe(self._mp, self._dp, byref(o))
        if st:
            _raise(st, self.message or _status_text(st), self.time)
        return Result(kinetic=o.kinetic, spring=o.spring, energy=o.kinetic + o.spring,
                      impulse=np.array(o.impulse[:]),
                      p_motor=o.p_motor, p_spring=o.p_spring, p_drag=o.p_drag,
                      p_caudal=o.p_caudal,
                      thrust=np.array([o.thrust[k][:] for k in range(4)]),
                      thrust_z=np.array(o.thrust_z[:]), max_motor_torque=o.max_motor_torque,
                      p_motor_positive=o.p_motor_positive, saturated=int(o.saturated),
                      immersed_fraction=o.immersed_fraction, ground_normal=o.ground_normal,
                      ground_friction=o.ground_friction)

    def impulse6(self):
        """All six components of the earth-frame impulse of bodies and added fluid at the
        current state (lh_impulse6, docs/3d.md): (P_x, P_y, P_z) N s, (L_x, L_y, L_z) N m s about
        the earth origin. A planar model: (P_x, P_y, 0, 0, 0, L_z), observe()'s impulse. Valid
        after reset, step or observe (the kinematics of the last evaluation)."""
        P = np.zeros(6)
        with self._lock:
            L.lh_impulse6(self._mp, self._dp, _ptr(P))
        return P

    def head_pose(self):
        """The head pose at the current state (lh_head_pose): a Result with pos (3,) m, quat (4,)
        (w, x, y, z) and yaw, pitch, roll (rad, Z-Y-X); a planar model: z = 0, pitch = roll = 0."""
        pos, quat, ypr = np.zeros(3), np.zeros(4), np.zeros(3)
        with self._lock:
            L.lh_head_pose(self._mp, self._dp, _ptr(pos), _ptr(quat), _ptr(ypr))
        return Result(pos=pos, quat=quat, yaw=float(ypr[0]), pitch=float(ypr[1]),
                      roll=float(ypr[2]))

    def midline(self, arc=False):
        """The midline at the current state (lh_midline): (x, y) earth positions (m) of the
        segments' frame origins head to tail and the tail tip; with arc=True also each vertex's
        distance from the nose along the straight body, m."""
        x, y, a = (np.zeros(L.lh_midline_size(self._mp)) for _ in range(3))
        with self._lock:
            k = L.lh_midline(self._mp, self._dp, _ptr(x), _ptr(y), _ptr(a))
        return (x[:k], y[:k], a[:k]) if arc else (x[:k], y[:k])

    def midline3d(self, arc=False):
        """The 3-D midline (lh_midline3d): (x, y, z) earth positions (m, z up) of the vertices of
        midline(); z = 0 for a planar model; with arc=True also the arc lengths, m."""
        x, y, z, a = (np.zeros(L.lh_midline_size(self._mp)) for _ in range(4))
        with self._lock:
            k = L.lh_midline3d(self._mp, self._dp, _ptr(x), _ptr(y), _ptr(z), _ptr(a))
        return (x[:k], y[:k], z[:k], a[:k]) if arc else (x[:k], y[:k], z[:k])

    def __repr__(self):
        return "<lighthill.Simulation of %s at t = %g s, control %s>" % (
            self.model.name, self.time, self.control)


# ---- one-cycle experiments ------------------------------------------------------------------------
def _cycle_args(model, gait, dt, cycle):
    model = _model_arg(model)
    gait = _gait_arg(model, gait)
    dt = _finite("dt", dt, GaitError)
    cycle = _integer("cycle", cycle, 0, ctype=_C_LONG)
    g = gait._c()
    err = _errbuf()  # lh_run_check, cycle <= LH_MAX_CYCLE, the steps of the run and of the cycle
    _check(L.lh_cycle_check(model._p, byref(g), dt, cycle, err, len(err)), err)
    return model, g, dt, cycle


def lateral(model, gait=None, dt=5e-4, cycle=3):
    """The lateral envelope over cycle K = cycle, [K T, (K+1) T] (lh_lateral, Fig. 9): for each
    midline vertex, head to tail tip, arc_m (from the nose along the straight body), lat_max_m
    (max |y|) and lat_half_range_m ((max y - min y)/2), y the displacement from the mean swimming
    line (the CLI's columns; the 1.x names arc, lat_max, ... answer with a DeprecationWarning);
    plus dir (2,) the unit head displacement over the cycle, head_mean (2,) m, samples, cycle.
    A 3-D model (docs/3d.md) also gets dir3 (3,) the unit 3-D head displacement, head_mean_z
    (m), vert_max_m and vert_half_range_m (per vertex) of the vertical displacement
    from the 3-D mean swimming line (the columns vert_* of `lighthill lateral`). The CLI's limits
    (lh_cycle_check): GaitError for a gait or dt lh_run_check refuses or a cycle of more than
    1e7 steps, OptionError for a cycle beyond 100000 or a run of more than 1e9 steps."""
    model, g, dt, cycle = _cycle_args(model, gait, dt, cycle)
    d = _Data(model)
    cap = L.lh_midline_size(model._p)
    arr = np.zeros((5, cap))  # arc, lat_max, lat_half_range, vert_max, vert_half_range
    out = L.lhLateral(cap=cap, arc=_ptr(arr[0]), lat_max=_ptr(arr[1]),
                      lat_half_range=_ptr(arr[2]), vert_max=_ptr(arr[3]),
                      vert_half_range=_ptr(arr[4]))
    st = L.lh_lateral(model._p, d._p, byref(g), dt, cycle, byref(out))
    if st:
        _raise(st, _data_msg(d), _data_time(d))
    k = out.np
    r = LateralResult(cycle=int(out.cycle), samples=int(out.samples),
                      dir=np.array(out.dir[:]), head_mean=np.array(out.head_mean[:]),
                      arc_m=arr[0, :k].copy(), lat_max_m=arr[1, :k].copy(),
                      lat_half_range_m=arr[2, :k].copy())
    if model.is_3d:
        r.update(dir3=np.array(out.dir3[:]), head_mean_z=float(out.head_mean_z),
                 vert_max_m=arr[3, :k].copy(), vert_half_range_m=arr[4, :k].copy())
    return r


def thrust_cycle(model, gait=None, dt=5e-4, cycle=3):
    """The four thrust components at every step of cycle K (lh_thrust_cycle, Fig. 10): t (ns,) s
    and thrust (ns, 4) N, columns reactive body, caudal, lateral drag, axial drag (earth-frame
    forces projected on dir, the unit head displacement over the cycle); mean (4,) the cycle means
    (sum of thrust dt / T, as `lighthill thrust` prints them), dir (2,), cycle. A 3-D model
    (lh_thrust_cycle3d, docs/3d.md): thrust along dir (3,), the unit 3-D head displacement, and
    thrust_z (ns, 4) the vertical (earth z, up) components of the same forces, N, with their
    cycle means mean_z (4,) (the columns *_z_n of `lighthill thrust`). Refused as lateral()
    refuses (lh_cycle_check), before the arrays are allocated."""
    model, g, dt, cycle = _cycle_args(model, gait, dt, cycle)
    cap = L.lh_cycle_samples(byref(g), dt)
    t = np.zeros(cap)
    thr = np.zeros((cap, 4))
    ns = c_long(0)
    d = _Data(model)
    dim3 = model.is_3d
    u = np.zeros(3 if dim3 else 2)
    thz = np.zeros((cap if dim3 else 0, 4))
    if dim3:
        st = L.lh_thrust_cycle3d(model._p, d._p, byref(g), dt, cycle, cap, _ptr(t), _ptr(thr),
                                 _ptr(thz), byref(ns), _ptr(u))
    else:
        st = L.lh_thrust_cycle(model._p, d._p, byref(g), dt, cycle, cap, _ptr(t), _ptr(thr),
                               byref(ns), _ptr(u))
    if st:
        _raise(st, _data_msg(d), _data_time(d))
    k = ns.value
    thr = thr[:k].copy()
    T = 1.0 / g.freq
    r = Result(cycle=cycle, t=t[:k].copy(), thrust=thr, dir=u,
               mean=(thr * dt).sum(axis=0) / T, columns=THRUST_COMPONENTS)
    if dim3:
        thz = thz[:k].copy()
        r.update(thrust_z=thz, mean_z=(thz * dt).sum(axis=0) / T)
    return r


# ---- recordings (what lighthill.animate and `lighthill view` draw) -------------------------------
def record(model, gait=None, duration=10.0, dt=5e-4, fps=25.0, integrator="rk4", rtol=None,
           atol=None):
    """Swim from rest (as swim) and record the midline and the thrust components fps times a
    simulated second, and every completed period (lh_record): frame k is the sample nearest
    t = k / fps. Returns a RecordingResult (a Result) with the fields of the recording JSON
    that `lighthill view` embeds (docs/file-formats.md, Recordings), arrays as numpy: t (n,) s; x, y (n, vertices) m,
    the midline head to tail tip, earth frame; thrust (n, 4, 2) N, the earth-frame reactive body,
    caudal, lateral drag and axial drag forces; periods, a list of {k, t_end, speed}; speed (m/s,
    NaN without a full period), model, body_length (m), gait (a dict as in the JSON), dt,
    duration, t_end, interval (s), fps, frames, vertices, status. lighthill.animate.render draws
    it; its save(path) writes the recording JSON (lighthill.load_recording reads it back).
    GaitError for a bad gait, dt or fps (1 / fps must be >= dt); DivergedError."""
    model = _model_arg(model)
    gait = _gait_arg(model, gait)
    o = _run_opts(duration, dt, 0.0, integrator, rtol, atol)
    fps = _finite("fps", fps, GaitError)
    if not (0 < fps <= 240):
        raise GaitError("fps: %g frames/s must be > 0 and <= 240" % fps)
    interval = 1.0 / fps
    if interval < o.dt:
        raise GaitError("fps: a frame every %g s is shorter than the step dt %g s" % (interval,
                                                                                     o.dt))
    g = gait._c()
    _run_check_opts(model, g, o)
    n = L.lh_record_frames(o.duration, interval)
    if not 1 <= n <= 1000000:
        raise GaitError("duration * fps: %d frames (at most 1e6)" % n)
    npmax = L.lh_midline_size(model._p)
    t = np.zeros(n)
    x = np.full((n, npmax), np.nan)
    y = np.full((n, npmax), np.nan)
    z = np.full((n, npmax), np.nan) if model.is_3d else None  # the side view of a 3-D model
    th = np.zeros((n, 4, 2))
    pcap = int(min(o.duration * g.freq + 2, 1e6))  # the periods kept (as the CLI keeps them)
    per = (L.lhPeriodStat * pcap)()
    rec = L.lhRecording(interval=interval, cap=n, t=_ptr(t), x=_ptr(x), y=_ptr(y),
                        thrust=_ptr(th), pcap=pcap,
                        periods=ctypes.cast(per, ctypes.c_void_p),
                        z=_ptr(z) if z is not None else None, stride=npmax)
    d = _Data(model)
    r = L.lhExpResult()
    st = L.lh_record(model._p, d._p, byref(g), byref(o), byref(rec), byref(r))
    if st:
        _raise(st, _data_msg(d), _data_time(d))
    k, nv = rec.n, rec.np
    res = r.res
    full = res.periods >= 1 and math.isfinite(res.speed)
    kept = min(rec.nperiods, pcap)
    from ._recording import RecordingResult
    return RecordingResult(
        format="lighthill recording", version=1, model=model.name,
        body_length=float(model.total_length),
        gait={"freq_hz": g.freq, "amp_deg": g.amp * 180.0 / math.pi, "waves": g.waves,
              "turn": g.turn, "ramp_s": g.ramp, "controller": "cpg" if g.cpg else "law"},
        dt=o.dt, duration=o.duration, t_end=res.t_end, interval=interval, fps=fps,
        speed=res.speed if full else float("nan"), status="ok" if full else "short",
        frames=k, vertices=nv, t=t[:k].copy(), x=x[:k, :nv].copy(), y=y[:k, :nv].copy(),
        thrust=th[:k].copy(),
        periods=[{"k": int(per[i].k), "t_end": per[i].t_end, "speed": per[i].speed}
                 for i in range(kept)],
        **({"z": z[:k, :nv].copy()} if z is not None else {}))
