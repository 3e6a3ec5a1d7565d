# SPDX-License-Identifier: MIT
"""sweep: a grid of gaits, in memory or into the sweep store's file (lighthill/sweep_store.h)."""
import math
from ctypes import byref

import numpy as np

from . import _lib as L
from ._errors import LighthillError, OptionError
from ._common import (SWEEP_COLUMNS, SWEEP_COLUMNS_3D, THRUST_COMPONENTS, _ENERGY, _array, _check,
                      _errbuf, _integer, _raise, _text)
from ._results import Result
from ._model import _model_arg, _run_opts, _saturated, _servo_check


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
