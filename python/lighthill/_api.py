# SPDX-License-Identifier: MIT
"""The Python API of lighthill over liblighthill (ctypes). No physics here: arguments are checked
and converted, the library computes, and its statuses become exceptions."""
import ctypes
import math
import numbers
import os
import re
import threading
import warnings
from ctypes import POINTER, byref, c_int, c_long, c_void_p, create_string_buffer

import numpy as np

from . import _lib as L
from ._errors import DivergedError, GaitError, LighthillError, ModelError, OptionError

__all__ = ["Model", "Gait", "Simulation", "Result", "SweepResult", "SwimResult", "LateralResult",
           "swim", "accel", "accel3d", "sweep", "lateral", "thrust_cycle", "THRUST_COMPONENTS",
           "SWEEP_COLUMNS", "SWEEP_COLUMNS_3D"]

THRUST_COMPONENTS = ("reactive", "caudal", "lateral", "axial")
SWEEP_COLUMNS = ("freq_hz", "amp_deg", "waves", "turn", "speed_mps", "thrust_reactive_n",
                 "thrust_caudal_n", "thrust_lateral_n", "thrust_axial_n", "max_motor_torque_nm",
                 "torque_limited", "radius_m", "power_motor_w", "power_motor_positive_w",
                 "power_drag_w", "power_caudal_w", "power_spring_w", "cost_of_transport",
                 "energy_per_m_j", "efficiency", "saturated_fraction", "status")
# a 3-D model's sweep (docs/3d.md): the depth rate and the mean pitch before status
SWEEP_COLUMNS_3D = SWEEP_COLUMNS[:-1] + ("vz_mps", "pitch_mean_rad", "status")
# the energy columns and the lhPeriodStat fields they come from
_ENERGY = (("power_motor_w", "power_motor"), ("power_motor_positive_w", "power_motor_positive"),
           ("power_drag_w", "power_drag"), ("power_caudal_w", "power_caudal"),
           ("power_spring_w", "power_spring"), ("cost_of_transport", "cost_of_transport"),
           ("energy_per_m_j", "energy_per_m"), ("efficiency", "efficiency"),
           ("saturated_fraction", "saturated_fraction"))


# ---- small helpers --------------------------------------------------------------------------------
def _errbuf():
    return create_string_buffer(L.LH_ERRLEN)


def _text(b):
    v = b.value if hasattr(b, "value") else bytes(b).split(b"\0", 1)[0]
    return v.decode("utf-8", "replace")


def _status_text(st):
    s = L.lh_status_str(st)
    return s.decode() if s else "status %d" % st


def _raise(st, msg, time=float("nan"), arg_error=GaitError):
    """The exception for a library status (st != LH_OK)."""
    msg = msg or _status_text(st)
    if st in (L.LH_ERR_DIVERGED, L.LH_ERR_SINGULAR):
        raise DivergedError(msg, time, st)
    if st in (L.LH_ERR_MODEL, L.LH_ERR_PARSE, L.LH_ERR_IO):
        raise ModelError(msg, st)
    if st == L.LH_ERR_ARG:
        raise arg_error(msg, st)
    if st == L.LH_ERR_NOMEM:
        raise MemoryError(msg)
    raise LighthillError(msg, st)


def _real(name, x):
    """A Python float from a real number (not a bool, str or array); NaN/inf are let through to
    the caller's check."""
    if isinstance(x, (bool, np.bool_)) or not isinstance(x, numbers.Real):
        raise TypeError("%s: expected a real number, got %s" % (name, type(x).__name__))
    return float(x)


def _finite(name, x, err=ValueError):
    v = _real(name, x)
    if not math.isfinite(v):
        raise err("%s: %r is not a finite number" % (name, v))
    return v


# the ranges of the C integer types the values go to (ctypes would wrap a larger one silently)
_C_INT = (-2 ** 31, 2 ** 31 - 1)
_C_LONG = (-2 ** (8 * ctypes.sizeof(c_long) - 1), 2 ** (8 * ctypes.sizeof(c_long) - 1) - 1)
_C_ULLONG = (0, 2 ** 64 - 1)


_MAX_STEPS = 1000000000  # LH_MAX_STEPS (lighthill.h): the most steps of one run


def _integer(name, x, lo=None, hi=None, ctype=_C_INT):
    """A Python int from an integer (not a bool), in lo..hi and in the range of the C type it is
    passed as (ValueError otherwise: ctypes would wrap it)."""
    if isinstance(x, (bool, np.bool_)) or not isinstance(x, numbers.Integral):
        raise TypeError("%s: expected an integer, got %s" % (name, type(x).__name__))
    x = int(x)
    if lo is not None and x < lo:
        raise ValueError("%s: %d must be >= %d" % (name, x, lo))
    if hi is not None and x > hi:
        raise ValueError("%s: %d must be <= %d" % (name, x, hi))
    if x > ctype[1]:
        raise ValueError("%s: %d is out of range (at most %d)" % (name, x, ctype[1]))
    if x < ctype[0]:
        raise ValueError("%s: %d is out of range (at least %d)" % (name, x, ctype[0]))
    return x


def _cstr(name, x):
    """The bytes of a str, bytes or path passed to C as a NUL-terminated string: a NUL inside
    would cut it short there, so it is refused (ValueError)."""
    b = os.fsencode(x) if isinstance(x, os.PathLike) else x
    b = b.encode("utf-8") if isinstance(b, str) else bytes(b)
    if b"\0" in b:
        raise ValueError("%s: %r has a NUL byte (a C string would end there)" % (name, x))
    return b


def _check(st, err, default=GaitError):
    """Raise for a failed library check (st != 0): OptionError when its message names a run
    option (the integrator, the servo, a tolerance, a size limit), else `default`."""
    if not st:
        return
    msg = _text(err) or _status_text(st)
    head = msg.split(":", 1)[0]
    if head in _OPTION_FIELDS or head.startswith(("rtol", "atol")):
        raise OptionError(msg, st)
    raise default(msg, st)


# the fields of the library's messages that are run options (OptionError), not gaits or dt
_OPTION_FIELDS = ("integrator", "servo", "control mode", "duration", "stop_distance", "cycle",
                  "sweep")


def _array(name, x, n=None):
    """A C-contiguous float64 copy/view of a 1-D array of finite reals (length n if given)."""
    if isinstance(x, (str, bytes)):
        raise TypeError("%s: expected an array of numbers, got %s" % (name, type(x).__name__))
    try:
        a = np.asarray(x)
    except Exception as e:  # ragged lists and the like
        raise ValueError("%s: not an array of numbers (%s)" % (name, e)) from None
    if a.dtype.kind not in "iuf" and not (a.dtype.kind == "O" and a.size == 0):
        if a.dtype.kind == "O":
            try:
                a = a.astype(float)
            except (TypeError, ValueError):
                raise TypeError("%s: expected an array of real numbers" % name) from None
        else:
            raise TypeError("%s: expected an array of real numbers, got dtype %s"
                            % (name, a.dtype))
    a = np.ascontiguousarray(a, dtype=float)
    if a.ndim != 1:
        raise ValueError("%s: expected a 1-D array%s, got shape %s"
                         % (name, "" if n is None else " of %d numbers" % n, a.shape))
    if n is not None and a.shape[0] != n:
        raise ValueError("%s: expected %d numbers, got %d" % (name, n, a.shape[0]))
    if not np.all(np.isfinite(a)):
        raise ValueError("%s: has a NaN or infinite entry" % name)
    return a


def _ptr(a):
    return c_void_p(a.ctypes.data)


class _Data:
    """An lhData of the library's (lh_data_new), sized to a model, freed with this object."""

    __slots__ = ("_p", "__weakref__")

    def __init__(self, model):
        p = L.lh_data_new(model._p)
        if not p:
            raise MemoryError("lh_data_new: out of memory (%d bodies)" % model.nbody)
        self._p = c_void_p(p)

    def __del__(self):
        p, self._p = getattr(self, "_p", None), None
        if p is not None and L is not None and L.lh_data_free is not None:
            L.lh_data_free(p)

    def addr(self, offset):
        """The address of the field at offset."""
        return self._p.value + offset

    def array(self, offset, count, ctype=None):
        """A numpy view of count entries of the array the pointer field at offset points to; the
        view keeps this lhData alive."""
        base = c_void_p.from_address(self._p.value + offset).value
        return self.view(base, count, ctype)

    def view(self, address, count, ctype=None):
        a = ((ctype or ctypes.c_double) * max(count, 1)).from_address(address)
        a._owner = self  # (numpy's view holds a, a holds the lhData)
        return np.ctypeslib.as_array(a)[:count]


def _nan_if_not_finite(v):
    return v if math.isfinite(v) else float("nan")


class Result(dict):
    """A dict whose keys are also attributes (r.speed_mps == r["speed_mps"]).

    A result whose keys were renamed in 2.0 (docs/python.md, The names of the results) still
    answers each 1.x name, r["speed"], r.speed and r.get("speed") alike, with the value under its
    new name and a DeprecationWarning; the old names are not among its keys (so "speed" in r is
    False, and iterating, dict(r) and pandas see the new names only). Aliases without a warning
    are names that stay: the JSON's name of a CSV column (a sweep's exceeds_torque_limit)."""

    _RENAMED = {}  # 1.x key -> its 2.0 key, or a function of the result (a regrouped value)
    _ALIASES = {}  # another name of a key, no warning

    def _old(self, k, level):
        new = self._ALIASES.get(k)
        if new is not None:
            return self[new]
        new = self._RENAMED.get(k) if isinstance(k, str) else None
        if new is None:
            raise KeyError(k)
        warnings.warn("lighthill: the result key %r is deprecated (a 1.x name), use %s" % (
            k, ("%r" % new) if isinstance(new, str) else new.__doc__), DeprecationWarning,
            stacklevel=level)
        return new(self) if callable(new) else self[new]

    def __missing__(self, k):  # r[old] (dict's own lookup failed)
        return self._old(k, 3)

    def __getattr__(self, k):
        if k in self:
            return dict.__getitem__(self, k)
        if k.startswith("__"):
            raise AttributeError(k)
        try:
            return self._old(k, 3)
        except KeyError:
            raise AttributeError(k) from None

    def get(self, k, default=None):
        """r[k], or default when k is neither a key nor a 1.x name of one."""
        if k in self:
            return dict.__getitem__(self, k)
        if k in self._RENAMED or k in self._ALIASES:
            return self._old(k, 3)
        return default

    def __dir__(self):
        return list(self.keys()) + list(super().__dir__())


def _regroup(fmt, names, doc):
    """The 1.x dict of a group of keys ({"caudal": r["thrust_caudal_n"], ...})."""
    def f(r):
        return {k: r[fmt % k] for k in names}
    f.__doc__ = doc
    return f


_POWERS = ("motor", "motor_positive", "drag", "caudal", "spring")


class SwimResult(Result):
    """What swim() returns (the keys of `lighthill swim --json` in its 2.0 names; the 1.x names
    answer with a DeprecationWarning: speed, speed_head, max_motor_torque, radius, t_end, dt,
    duration, torque_limited, thrust and power (dicts of the flat keys))."""

    _RENAMED = {"speed": "speed_mps", "speed_head": "speed_head_mps",
                "max_motor_torque": "max_motor_torque_nm", "radius": "radius_m",
                "t_end": "t_end_s", "dt": "dt_s", "duration": "duration_s",
                "torque_limited": "exceeds_torque_limit",
                "thrust": _regroup("thrust_%s_n", ("reactive", "caudal", "lateral", "axial"),
                                   "thrust_reactive_n, thrust_caudal_n, thrust_lateral_n, "
                                   "thrust_axial_n"),
                "power": _regroup("power_%s_w", _POWERS,
                                  "power_motor_w, power_motor_positive_w, power_drag_w, "
                                  "power_caudal_w, power_spring_w")}


class LateralResult(Result):
    """What lateral() returns; the 1.x names arc, lat_max, lat_half_range, vert_max and
    vert_half_range answer with a DeprecationWarning (now arc_m, ..., as the CLI's columns)."""

    _RENAMED = {k: k + "_m" for k in ("arc", "lat_max", "lat_half_range", "vert_max",
                                      "vert_half_range")}


# ---- gait -----------------------------------------------------------------------------------------
class _Conflict(ValueError, TypeError):
    """Two names of one field given together: a ValueError (also a TypeError, what 1.x raised)."""


class Gait:
    """A gait: the travelling-wave law (21) or the CPG (23).

    freq: nu, Hz (> 0); amp_deg: A, degrees (converted as the CLI does, amp = amp_deg pi / 180);
    waves: k, waves along the body; turn: alpha, turning offset (fraction of A); cpg: the CPG
    network generates the set points instead of the law; ramp: smooth start, s (0: off);
    cpg_w: coupling weight, 1/s; cpg_a: amplitude convergence rate, 1/s. amp: A in radians
    instead of amp_deg (give one of the two: both is a ValueError naming both, also a TypeError
    as in 1.x; neither: 25 deg; the only pair of names of one field a Gait takes). 3-D models
    (docs/3d.md): the pitch wave of the pitch motors, pitch_amp_deg, pitch_waves,
    pitch_offset_deg, pitch_phase_deg, and the roll wave, roll_* likewise (degrees; 0 by
    default; a run refuses a non-zero one the model has no motor for, lh_gait_model_check).
    The CPG for every motor (docs/3d.md): cpg_pitch_amp_deg, cpg_pitch_lag_deg,
    cpg_pitch_offset_deg and cpg_roll_* likewise (degrees; None: not given); any of them given
    gives each axis its own CPG chain (cpg_axes, lhGait.cpg_axes; the others 0), as the CLI's
    --cpg-pitch-amp etc.; they drive the motors under the CPG (cpg=True).
    Checked by lh_gait_check (GaitError); a Gait never changes once built: g.replace(turn=0.2)
    gives another one.
    """

    __slots__ = ("_g", "_amp_deg")
    _FIELDS = ("freq", "amp_deg", "waves", "turn", "cpg", "ramp", "cpg_w", "cpg_a")
    _FIELDS3 = ("pitch_amp_deg", "pitch_waves", "pitch_offset_deg", "pitch_phase_deg",
                "roll_amp_deg", "roll_waves", "roll_offset_deg", "roll_phase_deg")
    _FIELDS_CPG = ("cpg_pitch_amp_deg", "cpg_pitch_lag_deg", "cpg_pitch_offset_deg",
                   "cpg_roll_amp_deg", "cpg_roll_lag_deg", "cpg_roll_offset_deg")

    def __init__(self, freq=1.0, amp_deg=None, waves=0.5, turn=0.0, cpg=False, ramp=0.0,
                 cpg_w=10.0, cpg_a=20.0, *, amp=None, pitch_amp_deg=0.0, pitch_waves=0.0,
                 pitch_offset_deg=0.0, pitch_phase_deg=0.0, roll_amp_deg=0.0, roll_waves=0.0,
                 roll_offset_deg=0.0, roll_phase_deg=0.0, cpg_pitch_amp_deg=None,
                 cpg_pitch_lag_deg=None, cpg_pitch_offset_deg=None, cpg_roll_amp_deg=None,
                 cpg_roll_lag_deg=None, cpg_roll_offset_deg=None):
        g = L.lhGait()
        g.freq = _real("freq", freq)
        if amp is not None and amp_deg is not None:
            raise _Conflict("Gait: amp (rad) and amp_deg (deg) are both given: they are one "
                            "field, A; give one of the two")
        if amp is None:
            self._amp_deg = _real("amp_deg", 25.0 if amp_deg is None else amp_deg)
            g.amp = self._amp_deg * math.pi / 180.0  # as the CLI: s->amp_deg * M_PI / 180.0
        else:
            g.amp = _real("amp", amp)
            self._amp_deg = None
        g.waves = _real("waves", waves)
        g.turn = _real("turn", turn)
        g.ramp = _real("ramp", ramp)
        if not isinstance(cpg, (bool, np.bool_, numbers.Integral)) or int(cpg) not in (0, 1):
            raise TypeError("cpg: expected True or False, got %r" % (cpg,))
        g.cpg = int(bool(cpg))
        g.cpg_w = _real("cpg_w", cpg_w)
        g.cpg_a = _real("cpg_a", cpg_a)
        for law, vals in (("pitch", (pitch_amp_deg, pitch_waves, pitch_offset_deg,
                                     pitch_phase_deg)),
                          ("roll", (roll_amp_deg, roll_waves, roll_offset_deg, roll_phase_deg))):
            for name, v in zip(("amp", "waves", "offset", "phase"), vals):
                key = "%s_%s" % (law, name) + ("" if name == "waves" else "_deg")
                x = _real(key, v)
                setattr(g, "%s_%s" % (law, name), x if name == "waves" else x * math.pi / 180.0)
        cv = (cpg_pitch_amp_deg, cpg_pitch_lag_deg, cpg_pitch_offset_deg, cpg_roll_amp_deg,
              cpg_roll_lag_deg, cpg_roll_offset_deg)
        for key, v in zip(self._FIELDS_CPG, cv):
            if v is not None:
                setattr(g, key[:-4], _real(key, v) * math.pi / 180.0)
                g.cpg_axes = 1
        _check_gait(g)
        self._g = g

    @classmethod
    def _from_c(cls, c):
        self = cls.__new__(cls)
        self._g = L.lhGait.from_buffer_copy(c)
        self._amp_deg = None
        return self

    def _c(self):
        return L.lhGait.from_buffer_copy(self._g)

    freq = property(lambda s: s._g.freq, doc="nu, Hz")
    amp = property(lambda s: s._g.amp, doc="A, rad")
    amp_deg = property(lambda s: s._amp_deg if s._amp_deg is not None
                       else s._g.amp * 180.0 / math.pi, doc="A, degrees")
    waves = property(lambda s: s._g.waves, doc="k, waves along the body")
    turn = property(lambda s: s._g.turn, doc="alpha, turning offset, fraction of A")
    ramp = property(lambda s: s._g.ramp, doc="smooth start, s (0: off)")
    cpg = property(lambda s: bool(s._g.cpg), doc="the CPG (23) generates the set points")
    cpg_w = property(lambda s: s._g.cpg_w, doc="CPG coupling weight, 1/s")
    cpg_a = property(lambda s: s._g.cpg_a, doc="CPG amplitude convergence rate, 1/s")
    period = property(lambda s: 1.0 / s._g.freq, doc="T = 1/nu, s")
    pitch_amp_deg = property(lambda s: s._g.pitch_amp * 180.0 / math.pi, doc="A_p, degrees")
    pitch_waves = property(lambda s: s._g.pitch_waves, doc="k_p, pitch waves")
    pitch_offset_deg = property(lambda s: s._g.pitch_offset * 180.0 / math.pi,
                                doc="constant pitch set point, degrees")
    pitch_phase_deg = property(lambda s: s._g.pitch_phase * 180.0 / math.pi,
                               doc="phase of the pitch wave, degrees")
    roll_amp_deg = property(lambda s: s._g.roll_amp * 180.0 / math.pi, doc="roll amplitude, deg")
    roll_waves = property(lambda s: s._g.roll_waves, doc="roll waves")
    roll_offset_deg = property(lambda s: s._g.roll_offset * 180.0 / math.pi,
                               doc="constant roll set point, degrees")
    roll_phase_deg = property(lambda s: s._g.roll_phase * 180.0 / math.pi,
                              doc="phase of the roll wave, degrees")

    cpg_axes = property(lambda s: bool(s._g.cpg_axes),
                        doc="each axis its own CPG chain (a cpg_pitch_*/cpg_roll_* given)")
    cpg_pitch_amp_deg = property(lambda s: s._g.cpg_pitch_amp * 180.0 / math.pi,
                                 doc="A_p of the pitch CPG chain, degrees")
    cpg_pitch_lag_deg = property(lambda s: s._g.cpg_pitch_lag * 180.0 / math.pi,
                                 doc="phase lag between neighbouring pitch motors, degrees")
    cpg_pitch_offset_deg = property(lambda s: s._g.cpg_pitch_offset * 180.0 / math.pi,
                                    doc="offset of the pitch CPG chain, degrees")
    cpg_roll_amp_deg = property(lambda s: s._g.cpg_roll_amp * 180.0 / math.pi,
                                doc="amplitude of the roll CPG chain, degrees")
    cpg_roll_lag_deg = property(lambda s: s._g.cpg_roll_lag * 180.0 / math.pi,
                                doc="phase lag between neighbouring roll motors, degrees")
    cpg_roll_offset_deg = property(lambda s: s._g.cpg_roll_offset * 180.0 / math.pi,
                                   doc="offset of the roll CPG chain, degrees")

    def replace(self, **kw):
        """A copy with some fields changed (amp_deg or amp, not both)."""
        d = {k: getattr(self, k) for k in self._FIELDS + self._FIELDS3 if k != "amp_deg"}
        if self._g.cpg_axes:
            d.update({k: getattr(self, k) for k in self._FIELDS_CPG})
        if "amp_deg" not in kw:
            d["amp"] = kw.pop("amp", self.amp)
        d.update(kw)
        return Gait(**d)

    def as_dict(self):
        """The planar fields as a dict (freq, amp_deg, waves, turn, cpg, ramp, cpg_w, cpg_a):
        Gait(**g.as_dict()) is g (to the rounding of amp through degrees) for a gait without
        3-D laws."""
        return {k: getattr(self, k) for k in self._FIELDS}

    def _key(self):
        g = self._g
        return (g.freq, g.amp, g.waves, g.turn, g.ramp, g.cpg, g.cpg_w, g.cpg_a, g.pitch_amp,
                g.pitch_waves, g.pitch_offset, g.pitch_phase, g.roll_amp, g.roll_waves,
                g.roll_offset, g.roll_phase, g.cpg_axes, g.cpg_pitch_amp, g.cpg_pitch_lag,
                g.cpg_pitch_offset, g.cpg_roll_amp, g.cpg_roll_lag, g.cpg_roll_offset)

    def __eq__(self, other):  # the C struct's values (amp in rad), not how they were given
        return isinstance(other, Gait) and self._key() == other._key()

    def __hash__(self):
        return hash(self._key())

    def __repr__(self):
        return "Gait(freq=%r, amp_deg=%r, waves=%r, turn=%r, cpg=%r, ramp=%r)" % (
            self.freq, self.amp_deg, self.waves, self.turn, self.cpg, self.ramp)


def _check_gait(g):
    err = _errbuf()
    st = L.lh_gait_check(byref(g), err, len(err))
    if st:
        raise GaitError(_text(err) or _status_text(st), st)


def _gait_arg(model, gait):
    if gait is None:
        return model.default_gait()
    if not isinstance(gait, Gait):
        raise TypeError("gait: expected a lighthill.Gait, got %s" % type(gait).__name__)
    return gait


def _decimal_deg(amp):
    """The decimal number of degrees that converts to amp exactly (deg * pi / 180, as the loader
    and Gait(amp_deg=...)), the shortest of 15..17 digits, or None (the model writer's rule,
    docs/model-format.md, Writing)."""
    d0 = amp * 180.0 / math.pi
    if not math.isfinite(d0):
        return None
    for p in (15, 16, 17):
        d = float("%.*g" % (p, d0))
        if d * math.pi / 180.0 == amp:
            return d
    up = dn = d0
    for _ in range(16):
        up, dn = math.nextafter(up, math.inf), math.nextafter(dn, -math.inf)
        for d in (up, dn):
            if d * math.pi / 180.0 == amp:
                return d
    return None


# ---- model ----------------------------------------------------------------------------------------
class Model:
    """A robot model (an lhModel of the library's, sized to the robot, freed with this object).
    Constant once built: build one with Model.amphibot3(), Model.load(path), Model.from_json(text)
    or model.with_hydro()."""

    __slots__ = ("_p", "_info", "_layout", "_json", "__weakref__")

    def __init__(self):
        raise TypeError("use Model.amphibot3(), Model.load(path) or Model.from_json(text)")

    @classmethod
    def _new(cls, p=None):
        """A Model owning the lhModel p (an address; None: none yet, set _p before _done)."""
        self = object.__new__(cls)
        self._p = None if p is None else c_void_p(p)
        self._json = None
        return self

    def __del__(self):
        p, self._p = getattr(self, "_p", None), None
        if p is not None and L is not None and L.lh_model_free is not None:
            L.lh_model_free(p)

    @classmethod
    def _made(cls, st, out, err):
        """The Model of a constructor's *out (raising the constructor's error)."""
        if st:
            if out.value:
                L.lh_model_free(out)
            _raise(st, _text(err), arg_error=ModelError)
        if not out.value:
            raise MemoryError("lighthill: out of memory")
        return cls._new(out.value)._done()

    def _done(self):
        self._info = L.lh_model_info(self._p)
        self._layout = L.lh_state_layout(self._p)
        return self

    @classmethod
    def amphibot3(cls):
        """AmphiBot III exactly as Table 1 and section 5.2.2 of the paper."""
        p = L.lh_model_amphibot3()
        if not p:
            raise MemoryError("lh_model_amphibot3: out of memory")
        return cls._new(p)._done()

    @classmethod
    def amphibot_like(cls, nmod):
        """An AmphiBot-III-like robot of nmod SEA modules."""
        nmod = _integer("nmod", nmod, 1, L.LH_MODEL_MAXMOD)
        err, out = _errbuf(), c_void_p()
        st = L.lh_model_amphibot_like(nmod, byref(out), err, len(err))
        return cls._made(st, out, err)

    @classmethod
    def load(cls, path):
        """Read a model file (JSON, docs/model-format.md). ModelError with the loader's message."""
        if not isinstance(path, (str, bytes, os.PathLike)):
            raise TypeError("path: expected a str or os.PathLike, got %s" % type(path).__name__)
        path = _cstr("path", os.fspath(path))
        err, out = _errbuf(), c_void_p()
        st = L.lh_model_load_file(path, byref(out), err, len(err))
        return cls._made(st, out, err)

    @classmethod
    def from_json(cls, text, filename=None):
        """Parse a model from JSON text (str or bytes); filename only names it in messages."""
        if isinstance(text, str):
            text = text.encode("utf-8")
        elif not isinstance(text, (bytes, bytearray)):
            raise TypeError("text: expected str or bytes, got %s" % type(text).__name__)
        text = bytes(text)
        if b"\0" in text:
            raise ModelError("%s: the text has a NUL byte" % (filename or "<json>"))
        err, out = _errbuf(), c_void_p()
        fn = None if filename is None else _cstr("filename", os.fspath(filename))
        st = L.lh_model_load_json(text, len(text), fn, byref(out), err, len(err))
        return cls._made(st, out, err)

    def to_json(self):
        """The model as a model file (loading it back gives a bitwise identical model)."""
        if self._json is None:
            p = L.lh_model_to_json(self._p)
            if not p:
                raise MemoryError("lh_model_to_json: out of memory")
            try:
                self._json = ctypes.string_at(p).decode("utf-8")
            finally:
                L.lh_free(p)
        return self._json

    def copy(self):
        """An independent copy of the model (the same bytes: it runs bitwise the same)."""
        p = L.lh_model_copy(self._p)
        if not p:
            raise MemoryError("lh_model_copy: out of memory")
        return Model._new(p)._done()

    def with_hydro(self, reactive=None, caudal=None, resistive=None):
        """A new model with hydrodynamic sources switched on (True) or off (False); None keeps
        this model's setting (with_hydro(reactive=False) is the CLI's --no-reactive)."""
        flags = self._info.hydro
        for on, bit, name in ((reactive, L.LH_HYDRO_REACTIVE, "reactive"),
                              (caudal, L.LH_HYDRO_CAUDAL, "caudal"),
                              (resistive, L.LH_HYDRO_RESISTIVE, "resistive")):
            if on is None:
                continue
            if not isinstance(on, (bool, np.bool_)):
                raise TypeError("%s: expected True, False or None" % name)
            flags = (flags | bit) if on else (flags & ~bit)
        m = self.copy()
        err = _errbuf()
        st = L.lh_model_set_hydro(m._p, flags, err, len(err))
        if st:
            _raise(st, _text(err), arg_error=ModelError)
        return m._done()

    def with_saturation(self, saturate=True, speed_limit=None):
        """A new model whose servos cut the PD torque to torque_limit (N m) and, with
        speed_limit (rad/s, the servo's no-load speed; None keeps the model's), to the
        torque-speed line: the CLI's --saturate, model keys motor.saturate and motor.speed_limit
        (docs/conventions.md, Servo saturation). ModelError without a torque limit."""
        if not isinstance(saturate, (bool, np.bool_)):
            raise TypeError("saturate: expected True or False")
        m = self.copy()
        w = math.nan if speed_limit is None else _finite("speed_limit", speed_limit)
        err = _errbuf()
        st = L.lh_model_set_saturation(m._p, int(bool(saturate)), w, err, len(err))
        if st:
            _raise(st, _text(err), arg_error=ModelError)
        return m._done()

    def with_quadrature(self, quadrature):
        """A new model whose lateral drag integrals (16) are "gauss" (Gauss-Legendre with the
        model's gauss_points, the paper's) or "exact" (closed form): the CLI's --quadrature."""
        if quadrature not in ("gauss", "exact"):
            raise ValueError("quadrature: %r is not 'gauss' or 'exact'" % (quadrature,))
        m = self.copy()
        err = _errbuf()
        st = L.lh_model_set_quadrature(
            m._p, L.LH_QUAD_EXACT if quadrature == "exact" else L.LH_QUAD_GAUSS, err, len(err))
        if st:
            _raise(st, _text(err), arg_error=ModelError)
        return m._done()

    def with_values(self, values):
        """A new model with numeric values of its model file set by key (lh_model_set_values):
        {"segment.length[7]": 0.25, "fluid.cd": 2.0, "motor.kp": 40}; group.key sets the value or
        every item, group.key[i] item i from the head (docs/model-format.md). ModelError names
        the key of a value the rules refuse or a key the file does not have."""
        keys = [_cstr("values: key", str(k)) for k in values]
        vals = [_finite(str(k), v, ModelError) for k, v in values.items()]
        n = len(keys)
        ck = (ctypes.c_char_p * max(n, 1))(*keys)
        cv = (ctypes.c_double * max(n, 1))(*vals)
        m = self.copy()
        err = _errbuf()
        st = L.lh_model_set_values(self._p, n, ck, cv, m._p, err, len(err))
        if st:
            _raise(st, _text(err), arg_error=ModelError)
        return m._done()

    @property
    def quadrature(self):
        """"gauss" or "exact": how the lateral drag integrals (16) are computed."""
        return "exact" if self._info.quadrature == L.LH_QUAD_EXACT else "gauss"

    def default_gait(self):
        """The model file's gait (AmphiBot III: 1 Hz, 25 deg, 0.5 waves, no turn, the law)."""
        g = Gait._from_c(L.lh_model_gait(self._p))  # the model's lhGait, bit for bit
        g._amp_deg = _decimal_deg(g._g.amp)
        return g

    def value(self, key):
        """A numeric value of the model by its model-file key (lh_model_get_value, in the key's
        unit): "fluid.cd", "segment.length[7]", "joint.offset[2]" (a derived value too), or
        group.key for items that all agree. ModelError for a key the file does not have."""
        v = ctypes.c_double(0.0)
        err = _errbuf()
        st = L.lh_model_get_value(self._p, _cstr("key", str(key)), byref(v), err, len(err))
        if st:
            _raise(st, _text(err), arg_error=ModelError)
        return v.value

    def joint_axis(self, joint):
        """The unit axis a_j of joint j (1..njnt), as a tuple (lh_model_joint_axis)."""
        j = _integer("joint", joint, 1, self.njnt)
        a = (ctypes.c_double * 3)()
        L.lh_model_joint_axis(self._p, j, a)
        return tuple(a)

    def motor_law(self, motor):
        """"yaw", "pitch" or "roll": the law that drives motor i (1..nmotor) (docs/3d.md,
        Gaits; lh_model_motor_law)."""
        i = _integer("motor", motor, 1, self.nmotor)
        return ("yaw", "pitch", "roll")[L.lh_model_motor_law(self._p, i)]

    is_3d = property(lambda s: bool(L.lh_model_is_3d(s._p)),
                     doc="the 3-D path runs this model (lh_model_is_3d, docs/3d.md)")

    def stable_dt(self):
        """(dt, joint): the longest RK4 step lh_run_check accepts for this model, s, and the
        joint (1..n) that sets it (inf, 0 when no joint is stiff)."""
        j = c_int(0)
        return L.lh_stable_dt(self._p, byref(j)), j.value

    name = property(lambda s: L.lh_model_name(s._p).decode("utf-8"), doc="the model's name")
    nmod = property(lambda s: s._info.nmod, doc="modules")
    njnt = property(lambda s: s._info.njnt, doc="joints n")
    nbody = property(lambda s: s._info.nbody, doc="bodies n + 1")
    nmotor = property(lambda s: s._info.nmotor, doc="motor joints M")
    nq = property(lambda s: s._info.nq, doc="length of the state q")
    total_mass = property(lambda s: s._info.total_mass, doc="kg")
    total_length = property(lambda s: s._info.total_length, doc="nose to tail tip, straight, m")
    torque_limit = property(lambda s: s._info.torque_limit, doc="servo peak torque, N m (0: none)")
    ngauss = property(lambda s: s._info.ngauss, doc="Gauss points per segment")
    hydro = property(lambda s: {"reactive": bool(s._info.hydro & L.LH_HYDRO_REACTIVE),
                                "caudal": bool(s._info.hydro & L.LH_HYDRO_CAUDAL),
                                "resistive": bool(s._info.hydro & L.LH_HYDRO_RESISTIVE)},
                     doc="hydrodynamic sources in force")

    @property
    def layout(self):
        """Where each block of the state q starts: a dict of lhStateLayout."""
        return {k: getattr(self._layout, k) for k, _ in L.lhStateLayout._fields_}

    def __repr__(self):
        return "<lighthill.Model %s: %d modules, %d joints, %d motors>" % (
            self.name, self.nmod, self.njnt, self.nmotor)


def _model_arg(model):
    if not isinstance(model, Model):
        raise TypeError("model: expected a lighthill.Model, got %s" % type(model).__name__)
    return model


def _run_check(model, g, dt):
    err = _errbuf()
    _check(L.lh_run_check(model._p, byref(g), dt, err, len(err)), err)


def _gait_model_check(model, g):
    err = _errbuf()
    _check(L.lh_gait_model_check(model._p, byref(g), err, len(err)), err)


_INTEGRATORS = {"rk4": L.LH_INT_RK4, "dp54": L.LH_INT_DP54}


def _run_check_opts(model, g, o):
    err = _errbuf()
    _check(L.lh_run_check_opts(model._p, byref(g), byref(o), err, len(err)), err)


_SERVOS = {"pd": 0, "ideal": 1}  # LH_SERVO_PD, LH_SERVO_IDEAL


def _run_opts(duration, dt, stop_distance, integrator="rk4", rtol=None, atol=None, servo="pd"):
    """The lhRunOpts of a run, checked by lh_run_limits_check (the CLI's limits: OptionError for
    duration and stop_distance, GaitError for dt) and the names of integrator and servo."""
    if not isinstance(servo, str) or servo not in _SERVOS:
        raise OptionError("servo: %r is not 'pd' or 'ideal'" % (servo,))
    if not isinstance(integrator, str) or integrator not in _INTEGRATORS:
        raise OptionError("integrator: %r is not 'rk4' or 'dp54'" % (integrator,))
    if integrator == "rk4" and (rtol is not None or atol is not None):
        raise OptionError("rtol/atol: only with integrator='dp54' (RK4 has a fixed step, dt)")
    o = L.lh_run_opts_default()
    o.duration = _real("duration", duration)
    o.dt = _real("dt", dt)
    o.stop_distance = _real("stop_distance", stop_distance)
    err = _errbuf()
    _check(L.lh_run_limits_check(byref(o), err, len(err)), err)
    o.integrator = _INTEGRATORS[integrator]
    if rtol is not None:
        o.rtol = _finite("rtol", rtol, OptionError)
    if atol is not None:
        o.atol = _finite("atol", atol, OptionError)
    o.servo = _SERVOS[servo]
    return o


def _servo_check(servo, saturate):
    if servo == "ideal" and saturate is True:
        raise OptionError("servo='ideal' follows its set points with no limit: saturate=True does "
                         "not apply (use servo='pd')")


def _saturated(model, saturate):
    if saturate is None or saturate is False:
        return model
    if saturate is not True:
        raise TypeError("saturate: expected True, False or None")
    return model.with_saturation(True)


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


def _warning_names(bits):
    """The names of the LH_WARN_* bits set in bits (lh_warning_name; docs/file-formats.md)."""
    return [_text(L.lh_warning_name(b)) for b in (1, 2, 4, 8, 16) if bits & b]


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
        self._d = _Data(self._model)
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
        self.reset(gait)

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
        saturation): every field of lhObs."""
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
                      p_motor_positive=o.p_motor_positive, saturated=int(o.saturated))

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


# ---- sweeps ---------------------------------------------------------------------------------------
class SweepResult(Result):
    """The columns of `lighthill sweep` as numpy arrays (status: str, torque_limited: bool), rows
    in the CLI's order; exceeds_torque_limit is torque_limited (the name swim and the JSON give
    it)."""

    _ALIASES = {"exceeds_torque_limit": "torque_limited"}

    def to_pandas(self):
        """The columns as a pandas.DataFrame, in the CLI's order (needs pandas, which lighthill
        does not otherwise use)."""
        import pandas  # optional
        return pandas.DataFrame({k: self[k] for k in self})

    def rows(self):
        """The rows as dicts (handy without pandas)."""
        n = len(self["status"])
        return [{k: self[k][i] for k in self} for i in range(n)]


_FORWARD = dict(freq=[0.4, 0.6, 0.8, 1.0], amp_deg=[25.0, 30.0, 35.0, 40.0, 45.0],
                waves=[0.5, 0.75, 1.0, 1.25, 1.5], turn=[0.0])


def sweep(model, freq=None, amp_deg=None, waves=None, turn=(0.0,), threads=None, duration=10.0,
          dt=5e-4, stop_distance=5.0, cpg=False, speed_metric="earth", as_frame=False,
          integrator="rk4", rtol=None, atol=None, servo="pd", saturate=False, out=None):
    """A grid of gaits, each from rest, on `threads` cores (lh_sweep; None: all), as
    `lighthill sweep`: the cartesian product of freq (Hz), amp_deg (deg), waves and turn
    (defaults: the CLI's forward preset, paper 5.3.1), rows freq outermost, turn fastest.

    Returns a SweepResult (a dict of numpy arrays keyed by the CSV columns: freq_hz, amp_deg,
    waves, turn, speed_mps, thrust_{reactive,caudal,lateral,axial}_n, max_motor_torque_nm,
    torque_limited (bool; False where the CSV is empty, a row without a result: its
    max_motor_torque_nm is NaN; also as exceeds_torque_limit), radius_m (NaN for turn == 0), the
    energy columns power_{motor,motor_positive,drag,caudal,spring}_w, cost_of_transport,
    energy_per_m_j, efficiency, saturated_fraction (the last full period), for a 3-D model
    vz_mps (the depth rate) and pitch_mean_rad (the mean head pitch) of that period (docs/3d.md;
    SWEEP_COLUMNS_3D), status (str: ok, short, diverged, singular, invalid, error)); as_frame=True gives a
    pandas.DataFrame. A diverging gait is a row with status 'diverged' and NaN values. The other
    gait fields (ramp, CPG rates) are the model's gait; cpg=True uses the CPG. GaitError when a
    gait or dt is refused (the CLI refuses those before running too); OptionError for a grid of
    more than 1e7 gaits (lh_sweep_size_check, the CLI's limit) or an option.

    out="FILE.csv" writes the sweep as `lighthill sweep --out FILE.csv` does, through the same
    library store (lighthill/sweep_store.h): FILE.csv, FILE.csv.json (the metadata) and
    FILE.csv.lock, bitwise the CLI's files for the same grid and options; an existing FILE.csv
    is resumed (its rows are kept and not rerun; its metadata must match, else OptionError naming
    the file and what differs; OSError when it is locked by another sweep or cannot be written).
    The result is then read from the file's rows: the same values as without out.
    """
    model = _model_arg(model)
    axes = []
    for name, v in (("freq", freq), ("amp_deg", amp_deg), ("waves", waves), ("turn", turn)):
        if v is None:
            v = _FORWARD[name]
        a = _array(name, np.atleast_1d(v) if np.ndim(v) == 0 else v)
        if a.size == 0:
            raise ValueError("%s: an empty list" % name)
        axes.append(a)
    err = _errbuf()  # at most LH_MAX_SWEEP gaits, as the CLI (before anything is allocated)
    st = L.lh_sweep_size_check(float(np.prod([float(a.size) for a in axes])), err, len(err))
    if st:
        raise OptionError("sweep: the grid (%s) has %s" % (
            " x ".join(str(a.size) for a in axes), _text(err)), st)
    if threads is None:
        threads = 0
    else:
        threads = _integer("threads", threads, 1)
    if speed_metric not in ("earth", "head"):
        raise ValueError("speed_metric: %r is not 'earth' or 'head'" % (speed_metric,))
    o = _run_opts(duration, dt, stop_distance, integrator, rtol, atol, servo)
    _servo_check(servo, saturate)
    model = _saturated(model, saturate)
    base = model.default_gait().replace(cpg=bool(cpg))
    grid = np.array(np.meshgrid(*axes, indexing="ij")).reshape(4, -1)  # turn fastest
    n = grid.shape[1]
    gaits = (L.lhGait * n)()
    for i in range(n):
        g = base._c()
        g.freq = grid[0, i]
        g.amp = grid[1, i] * math.pi / 180.0  # as the CLI converts --amp
        g.waves = grid[2, i]
        g.turn = grid[3, i]
        err = _errbuf()
        st = L.lh_gait_check(byref(g), err, len(err)) or L.lh_run_check_opts(
            model._p, byref(g), byref(o), err, len(err))
        if st:
            try:
                _check(st, err)
            except LighthillError as e:  # the class of the refusal, the gait named
                raise type(e)("gait freq = %g Hz, amp = %g deg, waves = %g, turn = %g: %s"
                              % (grid[0, i], grid[1, i], grid[2, i], grid[3, i], e.message),
                              st) from None
        gaits[i] = g
    if out is not None:  # the library's sweep store: the CLI's files, resumed
        return _sweep_to_file(model, axes, base, o, threads, speed_metric == "head", out,
                              as_frame)
    results = (L.lhExpResult * n)()
    err = _errbuf()
    st = L.lh_sweep(model._p, gaits, n, byref(o), threads, results, None, None, err, len(err))
    if st:
        _raise(st, _text(err))
    names = SWEEP_COLUMNS_3D if model.is_3d else SWEEP_COLUMNS
    cols = _result_arrays(names, n)
    status = [_result_columns(cols, i, results[i], grid[3, i] != 0, speed_metric == "head")
              for i in range(n)]
    out = SweepResult(freq_hz=grid[0].copy(), amp_deg=grid[1].copy(), waves=grid[2].copy(),
                      turn=grid[3].copy())
    out.update(cols)
    out["status"] = np.array(status, dtype=str)
    out = SweepResult((k, out[k]) for k in names)
    return out.to_pandas() if as_frame else out


def _result_arrays(names, n):
    """The result columns of n rows (names[4:-1]): NaN, torque_limited False, to be filled."""
    cols = {k: np.full(n, np.nan) for k in names[4:-1]}
    cols["torque_limited"] = np.zeros(n, dtype=bool)
    return cols


def _sweep_to_file(model, axes, base, o, threads, head, out, as_frame):
    """sweep(out=...): the grid run into the file `out` by the library's store (resumed), the
    result read back from its rows (the CSV's text: %.17g, empty where there is no value)."""
    from . import _files
    rows, _ = _files.sweep_store(model._p, axes, base._c(), o, threads, head, out)
    names = SWEEP_COLUMNS_3D if model.is_3d else SWEEP_COLUMNS
    fields = [r.split(",") for r in rows]
    res = SweepResult()
    for j, k in enumerate(names):
        if k == "status":
            res[k] = np.array([f[j] for f in fields], dtype=str)
        elif k == "torque_limited":  # (a bool column, False where the CSV is empty)
            res[k] = np.array([f[j] == "1" for f in fields], dtype=bool)
        else:
            res[k] = np.array([float(f[j]) if f[j] else np.nan for f in fields])
    return res.to_pandas() if as_frame else res


def _result_columns(cols, i, r, turning, head=False):
    """Row i of the sweep's result columns (the CSV's values, NaN where it is empty) from the
    lhExpResult r; returns the status word."""
    res = r.res
    if res.status == L.LH_OK:  # else the CSV leaves every value empty
        cols["speed_mps"][i] = r.last.speed_head if head else res.speed
        for k, c in enumerate(THRUST_COMPONENTS):
            cols["thrust_%s_n" % c][i] = res.thrust[k]
        cols["max_motor_torque_nm"][i] = res.max_motor_torque
        if not math.isnan(res.max_motor_torque):
            cols["torque_limited"][i] = bool(r.torque_limited)
        if turning:
            cols["radius_m"][i] = res.radius
        for col, field in _ENERGY:
            cols[col][i] = getattr(r.last, field)
        if "vz_mps" in cols:  # a 3-D model
            cols["vz_mps"][i] = r.last.vz
            cols["pitch_mean_rad"][i] = r.last.pitch
    return L.lh_sweep_status(byref(r)).decode()


# ---- optimisation ---------------------------------------------------------------------------------
class OptimizeResult(Result):
    """What optimize() found: best (a dict of the CSV's columns for the best evaluation),
    found (bool), evaluations (int), design, local_runs, objective, and history (a SweepResult of
    numpy columns, one entry per evaluation in (start, k) order: evaluation, start, the sweep's
    columns, the model keys, objective, feasible; torque_limited and feasible bool)."""


# the gait variables: name, lhOptVarKind, the factor to the library's unit (amp: deg -> rad)
_OPT_GAIT = (("freq", 0, 1.0), ("amp_deg", 1, math.pi / 180.0), ("waves", 2, 1.0),
             ("turn", 3, 1.0))
_OPT_MODEL = 4


def optimize(model, objective="speed", freq=None, amp_deg=None, waves=None, turn=None,
             params=None, gait=None, constraint=True, evals=200, design=0, starts=0, xtol=0.0,
             seed=1, threads=None, duration=10.0, dt=5e-4, stop_distance=5.0, integrator="rk4",
             rtol=None, atol=None):
    """The fastest (objective="speed") or cheapest ("cot": cost of transport) gait within bounds
    under the model's servo torque limit (lh_optimize, as `lighthill optimize`; docs/optimize.md).

    freq (Hz), amp_deg (deg), waves, turn: a (lo, hi) pair to search, a number to fix, or None
    (the model's gait, or `gait`'s). When none is a pair, the search is over freq (0.4, 1.2),
    amp_deg (10, 50), waves (0.25, 2) minus those fixed. params: {"segment.length[7]": (lo, hi),
    ...}, numeric model values by their model-file key. constraint=False drops the torque
    constraint (a model without a limit has none). The runs: duration, dt, stop_distance (5 m, as
    the forward sweep), integrator. Deterministic in seed, whatever threads is.

    Returns an OptimizeResult; GaitError or ModelError for a bad problem (the library's message),
    RuntimeError when the library was built without NLopt."""
    model = _model_arg(model)
    if not L.lh_optimize_available():
        raise RuntimeError("lighthill: this liblighthill was built without NLopt (libnlopt-dev)")
    if objective not in ("speed", "cot"):
        raise ValueError("objective: %r is not 'speed' or 'cot'" % (objective,))
    base = _gait_arg(model, gait)
    fixed = {}
    ranges = []
    for (name, kind, scale), v in zip(_OPT_GAIT, (freq, amp_deg, waves, turn)):
        if v is None:
            continue
        if np.ndim(v) == 0:
            fixed[name] = _finite(name, v, GaitError)
        else:
            lo, hi = (_finite(name, x, GaitError) for x in v)
            ranges.append((name, kind, lo * scale, hi * scale))
    if fixed:
        base = base.replace(**fixed)
    if not ranges:
        default = {"freq": (0.4, 1.2), "amp_deg": (10.0, 50.0), "waves": (0.25, 2.0)}
        for name, kind, scale in _OPT_GAIT:
            if name in default and name not in fixed:
                lo, hi = default[name]
                ranges.append((name, kind, lo * scale, hi * scale))
    p = L.lh_opt_problem_default()
    p.nvar = 0
    variables = []
    for name, kind, lo, hi in ranges:
        v = p.var[p.nvar]
        v.kind, v.lo, v.hi = kind, lo, hi
        p.nvar += 1
        variables.append(name)
    for key, (lo, hi) in (params or {}).items():
        if p.nvar == L.LH_OPT_MAXVAR:
            raise ValueError("at most %d variables" % L.LH_OPT_MAXVAR)
        kb = _cstr("params: key", str(key))
        if len(kb) >= L.LH_OPT_KEYLEN:
            raise ValueError("params: key %r is too long" % (key,))
        v = p.var[p.nvar]
        v.kind, v.key = _OPT_MODEL, kb
        v.lo, v.hi = _finite(key, lo, ModelError), _finite(key, hi, ModelError)
        p.nvar += 1
        variables.append(str(key))
    p.objective = 0 if objective == "speed" else 1
    p.base = base._c()
    p.run = _run_opts(duration, dt, stop_distance, integrator, rtol, atol)
    p.torque_constraint = int(bool(constraint) and model._info.torque_limit > 0)
    p.max_evals = _integer("evals", evals, 2, ctype=_C_LONG)
    p.design = _integer("design", design, 0, ctype=_C_LONG)
    p.starts = _integer("starts", starts, 0)
    p.xtol = _finite("xtol", xtol)
    p.seed = _integer("seed", seed, 0, ctype=_C_ULLONG)
    p.threads = 0 if threads is None else _integer("threads", threads, 1)
    err = _errbuf()
    _check(L.lh_opt_check(model._p, byref(p), err, len(err)), err)
    evals_seen = []

    def on_eval(user, e, d):
        ev = e.contents
        ex = L.lhExpResult.from_buffer_copy(ev.r)
        evals_seen.append((ev.start, ev.k, [ev.x[i] for i in range(p.nvar)],
                           (ev.gait.freq, ev.gait.amp * 180.0 / math.pi, ev.gait.waves,
                            ev.gait.turn), ex, ev.objective, ev.feasible))
        return 0

    cb = L.OPT_EVAL_FN(on_eval)
    res = L.lhOptResult()
    err = _errbuf()
    st = L.lh_optimize(model._p, byref(p), cb, None, byref(res), err, len(err))
    if st:
        _raise(st, _text(err))
    evals_seen.sort(key=lambda t: (t[0], t[1]))
    n = len(evals_seen)
    keys = [k for k in variables if k not in ("freq", "amp_deg", "waves", "turn")]
    cols = _result_arrays(SWEEP_COLUMNS, n)
    hist = SweepResult(evaluation=np.arange(n),
                       start=np.array([t[0] for t in evals_seen], dtype=int))
    for c, name in enumerate(("freq_hz", "amp_deg", "waves", "turn")):
        hist[name] = np.array([t[3][c] for t in evals_seen])
    for key in keys:
        j = variables.index(key)
        hist[key] = np.array([t[2][j] for t in evals_seen])
    status = [_result_columns(cols, i, t[4], t[3][3] != 0) for i, t in enumerate(evals_seen)]
    hist.update(cols)
    hist["status"] = np.array(status, dtype=str)
    hist["objective"] = np.array([t[5] for t in evals_seen])
    hist["feasible"] = np.array([bool(t[6]) for t in evals_seen])
    best_i = next((i for i, t in enumerate(evals_seen)
                   if t[0] == res.best.start and t[1] == res.best.k), None)
    best = None if best_i is None else {k: (v[best_i].item() if hasattr(v[best_i], "item")
                                            else v[best_i]) for k, v in hist.items()}
    if best is not None:  # as the CLI's JSON best: torque_limited by its meaning, the warnings
        bx = evals_seen[best_i][4]
        undefined = math.isnan(bx.res.max_motor_torque)  # the JSON's null
        best["torque_limited"] = None if undefined else bool(bx.torque_limited)
        best["exceeds_torque_limit"] = best["torque_limited"]
        best["warnings"] = _warning_names(bx.warnings)
    return OptimizeResult(best=best, found=bool(res.found), evaluations=int(res.evaluations),
                          design=int(res.design), local_runs=int(res.starts),
                          objective=objective, variables=variables, history=hist)


# ---- calibration --------------------------------------------------------------------------------
class FitResult(Result):
    """What fit() found (the keys of `lighthill fit --json`, docs/fit.md): names (the fitted
    model keys, in the order given), params ({key: fitted value}), value, se, start, lo, hi
    (numpy arrays in the keys' order), at_bound (bool array), covariance and correlation
    (npar x npar arrays), chi2, chi2_start, chi2_reduced, dof, weighted, rows, measurements,
    simulations, evaluations, jacobians, converged, info, singular_values, identifiable,
    identifiability (the warning in words, None when identifiable), weakest_combination, and
    residuals: a dict of numpy columns,
    one entry per row, as `lighthill fit --out`'s CSV (line, freq_hz, amp_deg, waves, turn,
    duration_s, the data's pitch and roll law columns, then per measured quantity <name>,
    sigma_<name>, fitted_<name>, residual_<name>)."""


_FIT_GAIT = ("freq_hz", "amp_deg", "waves", "turn", "duration_s")
# a 3-D model's pitch and roll laws (docs/3d.md, Gaits): the Gait's fields of the same names
_FIT_LAWS = ("pitch_amp_deg", "pitch_waves", "pitch_offset_deg", "pitch_phase_deg",
             "roll_amp_deg", "roll_waves", "roll_offset_deg", "roll_phase_deg")
_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?\Z")


def _fit_quantities():
    return [L.lh_fit_quantity_name(q).decode() for q in range(L.LH_FIT_NQ)]


def _fit_columns_known():
    q = _fit_quantities()
    return ("unknown column (gait: freq_hz, amp_deg, waves, turn, duration_s; a 3-D model's: %s; "
            "measured: %s; sigma_<measured>)" % (", ".join(_FIT_LAWS), ", ".join(q)))


def _fit_csv(path):
    """The columns of a fit data file (as `lighthill fit --data` reads it: docs/fit.md) and each
    row's line; ValueError naming the file, the line and the column."""
    name = os.fspath(path)
    try:
        with open(name, "rb") as f:
            raw = f.read()
    except OSError as e:
        raise ValueError("data: %s: %s" % (name, e.strerror or e)) from None
    if b"\0" in raw:
        raise ValueError("data: %s: a NUL byte: not a text CSV" % name)
    text = raw.decode("utf-8", "replace")
    header, cols, lines, hline = None, None, [], 0
    for lineno, line in enumerate(text.split("\n"), 1):
        if not line.strip(" \t\r") or line.lstrip(" \t\r").startswith("#"):
            continue
        fields = [x.strip(" \t\r") for x in line.split(",")]
        if header is None:
            header, hline = fields, lineno
            for c, h in enumerate(header):
                if not _fit_column_ok(h):
                    raise ValueError("data: %s: line %d: column %d '%s': %s"
                                     % (name, lineno, c + 1, h, _fit_columns_known()))
                if header.index(h) != c:
                    raise ValueError("data: %s: line %d: column %d '%s' is given twice"
                                     % (name, lineno, c + 1, h))
            cols = {h: [] for h in header}
            continue
        if len(fields) != len(header):
            raise ValueError("data: %s: line %d: %s fields (the header has %d)"
                             % (name, lineno, "too few" if len(fields) < len(header)
                                else "too many", len(header)))
        for c, (h, x) in enumerate(zip(header, fields)):
            if not _NUMBER.match(x):
                raise ValueError("data: %s: line %d: column %d (%s): '%s' is not a finite number"
                                 % (name, lineno, c + 1, h, x[:60]))
            cols[h].append(float(x))
        lines.append(lineno)
    if header is None:
        raise ValueError("data: %s: empty: no header line" % name)
    if not lines:
        raise ValueError("data: %s: no measured rows after the header" % name)
    return ({h: np.array(v) for h, v in cols.items()}, lines, "%s: " % name,
            "%s: line %d: " % (name, hline))


def _fit_column_ok(h):
    q = _fit_quantities()
    return (h in _FIT_GAIT or h in _FIT_LAWS or h in q
            or (h.startswith("sigma_") and h[6:] in q))


def _fit_data(data):
    """(columns, lines or None, the prefix of messages, that of the header's) from a CSV path
    or columns."""
    if isinstance(data, (str, bytes, os.PathLike)):
        return _fit_csv(data)
    if isinstance(data, np.ndarray) and data.dtype.names:
        cols = {k: data[k] for k in data.dtype.names}
    elif hasattr(data, "keys"):
        cols = {k: data[k] for k in data.keys()}
    else:
        raise TypeError("data: expected a CSV path, a dict of columns or a structured array, got "
                        "%s" % type(data).__name__)
    out, n = {}, None
    for k, v in cols.items():
        if not isinstance(k, str) or not _fit_column_ok(k):
            raise ValueError("data: column %r: %s" % (k, _fit_columns_known()))
        try:
            a = np.asarray(v, dtype=float)
        except (TypeError, ValueError):
            raise ValueError("data: column %s: not numbers" % k) from None
        if a.ndim != 1:
            raise ValueError("data: column %s: expected one value per row (1-D), got shape %s"
                             % (k, a.shape))
        if n is not None and len(a) != n:
            raise ValueError("data: column %s has %d rows, the others %d" % (k, len(a), n))
        n = len(a)
        bad = np.flatnonzero(~np.isfinite(a))
        if len(bad):
            raise ValueError("data: column %s: row %d: %r is not a finite number"
                             % (k, bad[0] + 1, a[bad[0]]))
        out[k] = a
    if n is None:
        raise ValueError("data: no columns")
    if n == 0:
        raise ValueError("data: no rows")
    return out, None, "", ""


def _fit_where(lines, prefix, i):
    return "%sline %d" % (prefix, lines[i]) if lines else "row %d" % (i + 1)


def fit(model, data, params, gait=None, duration=10.0, dt=5e-4, stop_distance=0.0,
        integrator="rk4", rtol=None, atol=None, max_sims=None, ftol=None, xtol=None,
        fd_step=None, rcond=None, threads=None):
    """Fit numeric model values to measured runs (lh_fit, as `lighthill fit`; docs/fit.md):
    weighted nonlinear least squares by MINPACK's Levenberg-Marquardt, each residual a run from
    rest of a row's gait.

    data: the path of a CSV as `lighthill fit --data` reads, or columns of the same names (a dict
    of 1-D arrays, a structured array, a pandas DataFrame): freq_hz, amp_deg, waves, turn
    (required), duration_s (optional, else `duration`), a 3-D model's pitch and roll laws
    (optional: pitch_amp_deg, pitch_waves, pitch_offset_deg, pitch_phase_deg, roll_amp_deg,
    roll_waves, roll_offset_deg, roll_phase_deg, as Gait's fields; refused, naming the column,
    for a model without pitch or roll motors), one or more measured quantities
    (speed_mps, max_motor_torque_nm, radius_m, power_motor_w, cost_of_transport) and optional
    sigma_<name> (all measured or none). params: {"fluid.cd": (lo, hi), "fluid.cm": (lo, hi,
    start), ...}, model-file keys in their SI units; without a start, the model's value. gait:
    the rows' other gait values (ramp, controller, 3-D laws; default the model's). The runs:
    duration, dt, stop_distance (default 0: never, as the CLI), integrator, rtol, atol. The
    search: max_sims, ftol, xtol, fd_step, rcond (None: the CLI's defaults). Bit for bit the same
    whatever threads is.

    Returns a FitResult; warns (RuntimeWarning) when the values are not identifiable from the
    data or the fit did not converge. ValueError/TypeError for bad data or params (naming the
    line or row and the column), ModelError for a key the model refuses, GaitError for a row the
    model refuses, DivergedError or LighthillError when a run fails at the start or in a
    Jacobian, RuntimeError when the library was built without cminpack."""
    model = _model_arg(model)
    if not L.lh_fit_available():
        raise RuntimeError("lighthill: this liblighthill was built without cminpack "
                           "(libcminpack-dev)")
    cols, lines, prefix, hprefix = _fit_data(data)
    names = _fit_quantities()
    for k in _FIT_GAIT[:4]:
        if k not in cols:
            raise ValueError("data: %sthe column %s is missing (the gait needs freq_hz, amp_deg, "
                             "waves, turn)" % (hprefix, k))
    for nm in names:
        if "sigma_" + nm in cols and nm not in cols:
            raise ValueError("data: %ssigma_%s without a %s column" % (hprefix, nm, nm))
    measured = [q for q, nm in enumerate(names) if nm in cols]
    if not measured:
        raise ValueError("data: %sno measured column (%s)" % (hprefix, ", ".join(names)))
    if not isinstance(params, dict) or not params:
        raise ValueError("params: nothing to fit: give {key: (lo, hi)} or {key: (lo, hi, start)}, "
                         "e.g. {'fluid.cd': (0.5, 4)}")
    if len(params) > L.LH_FIT_MAXPAR:
        raise ValueError("params: at most %d values, got %d" % (L.LH_FIT_MAXPAR, len(params)))
    p = L.lh_fit_problem_default()
    keys = []
    for key, rng in params.items():
        if not isinstance(key, str):
            raise TypeError("params: key %r: expected a str (a model-file key)" % (key,))
        kb = _cstr("params: key", key)
        if not kb or len(kb) >= L.LH_FIT_KEYLEN:
            raise ValueError("params: key %r is empty or too long" % (key,))
        if isinstance(rng, (str, bytes)) or np.ndim(rng) != 1 or len(rng) not in (2, 3):
            raise ValueError("params: %s: %r is not (lo, hi) or (lo, hi, start)" % (key, rng))
        lo = _finite("params: %s: lo" % key, rng[0])
        hi = _finite("params: %s: hi" % key, rng[1])
        if not lo < hi:
            raise ValueError("params: %s: the range (%g, %g) needs lo < hi" % (key, lo, hi))
        x0 = float("nan")
        if len(rng) == 3:
            x0 = _finite("params: %s: start" % key, rng[2])
            if not lo <= x0 <= hi:
                raise ValueError("params: %s: the start %g is outside [%g, %g]" % (key, x0, lo, hi))
        v = p.par[p.npar]
        v.key, v.lo, v.hi, v.x0 = kb, lo, hi, x0
        p.npar += 1
        keys.append(key)
    n = len(cols["freq_hz"])
    if n > L.LH_FIT_MAXROWS:
        raise ValueError("data: %s%d rows: at most %d" % (prefix, n, L.LH_FIT_MAXROWS))
    base = _gait_arg(model, gait)._c()
    for k in _FIT_LAWS:  # a pitch (roll) law only for a model with such motors, as the CLI
        if k in cols:
            probe = L.lhGait.from_buffer_copy(base)
            for f in _FIT_LAWS:
                setattr(probe, f.replace("_deg", ""), 0.0)
            setattr(probe, k.replace("_deg", ""), 1.0)
            if L.lh_gait_model_check(model._p, byref(probe), None, 0):
                law = k.split("_")[0]
                col = "column %d" % (list(cols).index(k) + 1) if lines else "column"
                raise ValueError("data: %s%s '%s': a %s law, but the model %s has no %s motor "
                                 "(no joint axis along %s; docs/3d.md): the column is for a 3-D "
                                 "model such as models/eel3d.json"
                                 % (hprefix, col, k, law, model.name, law,
                                    "y" if law == "pitch" else "x"))
    rows = (L.lhFitRow * n)()
    nan = float("nan")
    for i in range(n):
        r = rows[i]
        g = L.lhGait.from_buffer_copy(base)
        g.freq = cols["freq_hz"][i]
        g.amp = cols["amp_deg"][i] * math.pi / 180.0  # as the CLI converts amp_deg
        g.waves = cols["waves"][i]
        g.turn = cols["turn"][i]
        for k in _FIT_LAWS:  # degrees but for the waves, as the CLI converts them
            if k in cols:
                v = cols[k][i]
                setattr(g, k.replace("_deg", ""), v if k.endswith("waves") else v * math.pi / 180.0)
        r.gait = g
        if "duration_s" in cols:
            d = cols["duration_s"][i]
            if not d > 0:
                raise ValueError("data: %s: column duration_s: %g s must be > 0"
                                 % (_fit_where(lines, prefix, i), d))
            r.duration = d
        for q, nm in enumerate(names):
            r.value[q] = cols[nm][i] if nm in cols else nan
            s = cols["sigma_" + nm][i] if "sigma_" + nm in cols else nan
            if not math.isnan(s) and not s > 0:
                raise ValueError("data: %s: column sigma_%s: %g must be > 0"
                                 % (_fit_where(lines, prefix, i), nm, s))
            r.sigma[q] = s
    p.nrow = n
    p.rows = ctypes.cast(rows, POINTER(L.lhFitRow))
    p.run = _run_opts(duration, dt, stop_distance, integrator, rtol, atol)
    if max_sims is not None:
        p.max_sims = _integer("max_sims", max_sims, 1, L.LH_FIT_MAXSIMS, ctype=_C_LONG)
    for name, val, hi in (("ftol", ftol, 1), ("xtol", xtol, 1), ("fd_step", fd_step, 0.1),
                          ("rcond", rcond, 1)):
        if val is not None:
            x = _finite(name, val)
            if not 0 < x < hi:
                raise ValueError("%s: %g must be in (0, %g)" % (name, x, hi))
            setattr(p, name, x)
    p.threads = 0 if threads is None else _integer("threads", threads, 1, 4096)

    def where(msg):  # the library's "row N: ..." as the CSV's line
        m = re.match(r"row (\d+): ", msg)
        if m and lines and 1 <= int(m.group(1)) <= n:
            return "%sline %d: %s" % (prefix, lines[int(m.group(1)) - 1], msg[m.end():])
        return msg[5:] if msg.startswith("fit: ") else msg

    err = _errbuf()
    st = L.lh_fit_check(model._p, byref(p), err, len(err))
    if st:
        raw = _text(err) or _status_text(st)
        if raw.startswith("row "):  # a row the model refuses: its line or row named
            raise GaitError("data: " + where(raw), st)
        _check(st, _errbuf_of(where(raw)), ModelError)
    res = L.lhFitResult()
    fitted = np.full(n * L.LH_FIT_NQ, np.nan)
    err = _errbuf()
    st = L.lh_fit(model._p, byref(p), L.FIT_FN(), None, byref(res),  # FIT_FN(): NULL
                  fitted.ctypes.data, err, len(err))
    if st:
        _raise(st, where(_text(err)), arg_error=ModelError)
    fitted = fitted.reshape(n, L.LH_FIT_NQ)
    k = p.npar
    weighted = bool(res.weighted)
    resid = Result(line=np.array(lines if lines else [], dtype=int) if lines else None,
                   freq_hz=cols["freq_hz"].copy(), amp_deg=cols["amp_deg"].copy(),
                   waves=cols["waves"].copy(), turn=cols["turn"].copy(),
                   duration_s=np.array([rows[i].duration if rows[i].duration > 0
                                        else p.run.duration for i in range(n)]))
    for law in _FIT_LAWS:  # the law columns the data have, as --out's
        if law in cols:
            resid[law] = cols[law].copy()
    for q in measured:
        nm = names[q]
        m = cols[nm].copy()
        s = cols["sigma_" + nm].copy() if weighted else np.ones(n)
        f = fitted[:, q].copy()
        resid[nm], resid["sigma_" + nm], resid["fitted_" + nm] = m, s, f
        resid["residual_" + nm] = (f - m) / s
    arr = lambda a: np.array([a[i] for i in range(k)])  # noqa: E731
    mat = lambda a: np.array([[a[i * k + j] for j in range(k)] for i in range(k)])  # noqa: E731
    out = FitResult(
        names=keys, params={key: res.x[i] for i, key in enumerate(keys)}, value=arr(res.x),
        se=arr(res.se), start=arr(res.x0), lo=np.array([p.par[i].lo for i in range(k)]),
        hi=np.array([p.par[i].hi for i in range(k)]),
        at_bound=np.array([bool(res.at_bound[i]) for i in range(k)]),
        covariance=mat(res.cov), correlation=mat(res.corr), chi2=res.chi2,
        chi2_start=res.chi2_start, chi2_reduced=res.chi2_red, dof=int(res.nres - k),
        weighted=weighted, rows=n, measurements=int(res.nres), simulations=int(res.sims),
        evaluations=int(res.evaluations), jacobians=int(res.jacobians),
        converged=bool(res.converged), info=_text(res.info_text),
        singular_values=arr(res.sv), identifiable=bool(res.identifiable),
        identifiability=None if res.identifiable else _text(res.identifiability),
        weakest_combination=arr(res.null_vec), residuals=resid)
    if not out.identifiable:
        warnings.warn("lighthill.fit: " + out.identifiability, RuntimeWarning, stacklevel=2)
    if not out.converged:
        warnings.warn("lighthill.fit: " + out.info, RuntimeWarning, stacklevel=2)
    return out


def _errbuf_of(msg):
    b = _errbuf()
    b.value = msg.encode("utf-8", "replace")[:len(b) - 1]
    return b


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
