# SPDX-License-Identifier: MIT
"""The results: Result (a dict whose keys are attributes too), SwimResult, LateralResult."""
import math
import warnings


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
