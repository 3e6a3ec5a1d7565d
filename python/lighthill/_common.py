# SPDX-License-Identifier: MIT
"""Shared by the Python API's modules: the library's message buffers and statuses as
exceptions, the checks and conversions of arguments, the lhData wrapper, the names of the
result columns."""
import ctypes
import math
import numbers
import os
from ctypes import c_long, c_void_p, create_string_buffer

import numpy as np

from . import _lib as L
from ._errors import DivergedError, GaitError, LighthillError, ModelError, OptionError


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


class _Borrowed(_Data):
    """An lhData that another object owns (a Batch's robot): kept alive by it, never freed
    here."""

    __slots__ = ("_owner",)

    def __init__(self, address, owner):
        self._p = c_void_p(address)
        self._owner = owner

    def __del__(self):
        pass


def _warning_names(bits):
    """The names of the LH_WARN_* bits set in bits (lh_warning_name; docs/file-formats.md)."""
    return [_text(L.lh_warning_name(b)) for b in (1, 2, 4, 8, 16) if bits & b]


def _errbuf_of(msg):
    b = _errbuf()
    b.value = msg.encode("utf-8", "replace")[:len(b) - 1]
    return b
