# SPDX-License-Identifier: MIT
"""optimize: the gait (and model values) that maximise an objective (lh_optimize)."""
import math
from ctypes import byref

import numpy as np

from . import _lib as L
from ._errors import GaitError, ModelError
from ._common import (SWEEP_COLUMNS, _C_LONG, _C_ULLONG, _check, _cstr, _errbuf, _finite, _integer,
                      _raise, _text, _warning_names)
from ._results import Result
from ._model import _gait_arg, _model_arg, _run_opts
from ._sweep import SweepResult, _result_arrays, _result_columns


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
# the pitch and roll laws of a 3-D gait (docs/3d.md, Optimisation in 3-D): name (the CSV column),
# lhOptVarKind, the factor to the library's unit
_OPT_LAWS = tuple((name, 5 + i, 1.0 if name.endswith("waves") else math.pi / 180.0)
                  for i, name in enumerate(("pitch_amp_deg", "pitch_waves", "pitch_offset_deg",
                                            "pitch_phase_deg", "roll_amp_deg", "roll_waves",
                                            "roll_offset_deg", "roll_phase_deg")))
_OBJECTIVES = ("speed", "cot", "depth_rate", "climb_rate", "level")  # lhObjective's order


def optimize(model, objective="speed", freq=None, amp_deg=None, waves=None, turn=None,
             params=None, gait=None, constraint=True, evals=200, design=0, starts=0, xtol=0.0,
             seed=1, threads=None, duration=10.0, dt=5e-4, stop_distance=5.0, integrator="rk4",
             rtol=None, atol=None, laws=None, min_speed=None, roll_weight=None):
    """The fastest (objective="speed") or cheapest ("cot": cost of transport) gait within bounds
    under the model's servo torque limit (lh_optimize, as `lighthill optimize`; docs/optimize.md).

    freq (Hz), amp_deg (deg), waves, turn: a (lo, hi) pair to search, a number to fix, or None
    (the model's gait, or `gait`'s). When none is a pair, the search is over freq (0.4, 1.2),
    amp_deg (10, 50), waves (0.25, 2) minus those fixed. params: {"segment.length[7]": (lo, hi),
    ...}, numeric model values by their model-file key. constraint=False drops the torque
    constraint (a model without a limit has none). The runs: duration, dt, stop_distance (5 m, as
    the forward sweep), integrator. Deterministic in seed, whatever threads is.

    3-D models (docs/3d.md, Optimisation in 3-D): laws={"pitch_offset_deg": (lo, hi), ...} searches
    the pitch and roll laws (pitch_amp_deg, pitch_waves, pitch_offset_deg, pitch_phase_deg and
    roll_*; fixed values go in `gait`); objective="depth_rate" minimises the last period's depth
    rate vz (the fastest dive), "climb_rate" maximises it, "level" minimises |vz| + roll_weight
    |mean roll| (roll_weight m/s per rad, default 1) subject to speed >= min_speed (m/s, needed).
    The history then has vz_mps, pitch_mean_rad and roll_mean_rad.

    Returns an OptimizeResult; GaitError or ModelError for a bad problem (the library's message),
    RuntimeError when the library was built without NLopt."""
    model = _model_arg(model)
    if not L.lh_optimize_available():
        raise RuntimeError("lighthill: this liblighthill was built without NLopt (libnlopt-dev)")
    if objective not in _OBJECTIVES:
        raise ValueError("objective: %r is not one of %s" % (objective, ", ".join(_OBJECTIVES)))
    if objective != "level" and (min_speed is not None or roll_weight is not None):
        raise ValueError("min_speed and roll_weight are for objective='level'")
    if objective == "level" and min_speed is None:
        raise ValueError("objective='level' needs min_speed (m/s, > 0)")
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
    law_names = dict((n, (k, f)) for n, k, f in _OPT_LAWS)
    for name, v in (laws or {}).items():
        if name not in law_names:
            raise ValueError("laws: %r is not one of %s" % (name, ", ".join(law_names)))
        lo, hi = (_finite(name, x, GaitError) for x in v)
        kind, scale = law_names[name]
        ranges.append((name, kind, lo * scale, hi * scale))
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
    p.objective = _OBJECTIVES.index(objective)
    if objective == "level":
        p.min_speed = _finite("min_speed", min_speed)
        if roll_weight is not None:
            p.roll_weight = _finite("roll_weight", roll_weight)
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
                            ev.gait.turn), ex, ev.objective, ev.feasible,
                           (ex.last.vz, ex.last.pitch, ex.last.roll)))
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
    law_keys = [k for k in keys if k in law_names]
    cols = _result_arrays(SWEEP_COLUMNS, n)
    hist = SweepResult(evaluation=np.arange(n),
                       start=np.array([t[0] for t in evals_seen], dtype=int))
    for c, name in enumerate(("freq_hz", "amp_deg", "waves", "turn")):
        hist[name] = np.array([t[3][c] for t in evals_seen])
    for key in keys:
        j = variables.index(key)
        f = 180.0 / math.pi if key in law_keys and key.endswith("_deg") else 1.0  # as the CLI
        hist[key] = np.array([t[2][j] * f for t in evals_seen])
    status = [_result_columns(cols, i, t[4], t[3][3] != 0) for i, t in enumerate(evals_seen)]
    hist.update(cols)
    hist["status"] = np.array(status, dtype=str)
    if p.objective >= 2:  # a 3-D objective: the last period's 3-D means, as the CLI's columns
        for c, name in enumerate(("vz_mps", "pitch_mean_rad", "roll_mean_rad")):
            hist[name] = np.array([t[7][c] for t in evals_seen])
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
